#include "grainflow/dem/single_contact.hpp"

#include <cmath>
#include <string>

#include "grainflow/core/error.hpp"

namespace gf::dem {

namespace {

void check_sphere(const Materials& mat, const SphereState& s, const char* name) {
  const std::string k = std::string("contact.") + name;
  core::require_positive(k + ".radius", s.radius, "m");
  core::require_positive(k + ".mass", s.mass, "kg");
  if (s.type < 0 || s.type >= mat.n_types())
    throw core::InputError(k + ".type", std::to_string(s.type), "[0, " + std::to_string(mat.n_types() - 1) + "]",
                           "-");
}

template <RollingModel kRoll, CoulombCap kCap>
ContactResult eval(const PairMaterial& pm, const ContactFlags& fl, double R_eff, double m_eff, double I_r,
                   const Vec3& n, double delta, double c_i, double c_j, const Vec3& v_rel, const Vec3& w_i,
                   const Vec3& w_j, const Vec3& w_roll, double dt, bool update, Vec3& xi, Vec3& M) {
  return contact_kernel_w<kRoll, kCap>(pm, fl, R_eff, m_eff, I_r, n, delta, c_i, c_j, v_rel, w_i, w_j, w_roll, dt,
                                       update, xi, M);
}

// The kernel instance chosen by the options, as in DemSolver::compute_forces.
ContactResult dispatch(const ContactOptions& o, const PairMaterial& pm, double R_eff, double m_eff, double I_r,
                       const Vec3& n, double delta, double c_i, double c_j, const Vec3& v_rel, const Vec3& w_i,
                       const Vec3& w_j, const Vec3& w_roll, double dt, bool update, Vec3& xi, Vec3& M) {
  const ContactFlags fl = ContactFlags::from(o);
  const bool dc = o.coulomb_cap == CoulombCap::spring_dashpot;
#define GF_DEM_CASE(R)                                                                                        \
  case R:                                                                                                     \
    return dc ? eval<R, CoulombCap::spring_dashpot>(pm, fl, R_eff, m_eff, I_r, n, delta, c_i, c_j, v_rel, w_i, \
                                                    w_j, w_roll, dt, update, xi, M)                           \
              : eval<R, CoulombCap::spring>(pm, fl, R_eff, m_eff, I_r, n, delta, c_i, c_j, v_rel, w_i, w_j, w_roll, \
                                            dt, update, xi, M);
  switch (o.rolling) {
    GF_DEM_CASE(RollingModel::none)
    GF_DEM_CASE(RollingModel::epsd2)
    GF_DEM_CASE(RollingModel::epsd)
    GF_DEM_CASE(RollingModel::cdt)
  }
#undef GF_DEM_CASE
  return {};
}

}  // namespace

SingleContact sphere_sphere_contact(const Materials& mat, const ContactOptions& opt, const SphereState& i,
                                    const SphereState& j, const Vec3& xi, const Vec3& M, double dt, bool update) {
  check_sphere(mat, i, "i");
  check_sphere(mat, j, "j");
  SingleContact r;
  const Vec3 d = i.x - j.x;
  const double dist = norm(d);
  r.delta_n = i.radius + j.radius - dist;  // docs/theory/contact.md §1.1
  if (!(r.delta_n > 0.0) || dist == 0.0) return r;
  r.touching = true;
  r.n = d / dist;
  const double R_eff = i.radius * j.radius / (i.radius + j.radius);
  const double m_eff = 1.0 / (1.0 / i.mass + 1.0 / j.mass);  // docs/theory/contact.md §1.1
  const double Ii = 1.4 * i.mass * i.radius * i.radius, Ij = 1.4 * j.mass * j.radius * j.radius;
  r.xi = xi;
  r.M = M;
  const ContactResult c = dispatch(opt, mat.pair(i.type, j.type), R_eff, m_eff, 1.0 / (1.0 / Ii + 1.0 / Ij), r.n,
                                   r.delta_n, i.radius - 0.5 * r.delta_n, j.radius - 0.5 * r.delta_n, i.v - j.v,
                                   i.omega, j.omega, i.omega - j.omega, dt, update, r.xi, r.M);
  r.F_n = c.F_n;
  r.F_i = c.F_i;
  r.T_i = c.T_i;
  r.T_j = c.T_j;
  return r;
}

SingleContact sphere_plane_contact(const Materials& mat, const ContactOptions& opt, const SphereState& i,
                                   const Vec3& point, const Vec3& normal, int wall_type, const Vec3& wall_velocity,
                                   const Vec3& xi, const Vec3& M, double dt, bool update) {
  check_sphere(mat, i, "i");
  if (wall_type < 0 || wall_type >= mat.n_types())
    throw core::InputError("contact.wall_type", std::to_string(wall_type),
                           "[0, " + std::to_string(mat.n_types() - 1) + "]", "-");
  const double nn = norm(normal);
  if (!(nn > 0.0)) throw core::InputError("contact.normal", "|n| = " + core::to_str(nn), "> 0", "-");
  SingleContact r;
  r.n = normal / nn;
  const double h = dot(i.x - point, r.n);
  r.delta_n = i.radius - h;
  if (!(r.delta_n > 0.0)) return r;
  r.touching = true;
  r.xi = xi;
  r.M = M;
  const double c_i = i.radius - 0.5 * r.delta_n;
  const ContactResult c = dispatch(opt, mat.pair(i.type, wall_type), i.radius, i.mass,
                                   1.4 * i.mass * i.radius * i.radius, r.n, r.delta_n, c_i, 0.0, i.v - wall_velocity,
                                   i.omega, Vec3{}, wall_rolling_spin(i.omega, c_i, h), dt, update, r.xi,
                                   r.M);  // docs/theory/contact.md §1.8, README F3
  r.F_n = c.F_n;
  r.F_i = c.F_i;
  r.T_i = c.T_i;
  return r;
}

}  // namespace gf::dem
