// Python names of the dem layer (grainflow._engine): the single-contact
// functions (STYLE.md §1.2), so that Python
// tests can evaluate one sphere–sphere or sphere–wall contact with the same
// kernel the solver runs. Vectors are numpy arrays of shape (3,).
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <string>

#include "grainflow/core/error.hpp"
#include "grainflow/dem/case_config.hpp"
#include "grainflow/dem/materials.hpp"
#include "grainflow/dem/single_contact.hpp"

namespace nb = nanobind;
using gf::core::Vec3;

namespace {

using Vec3In = nb::ndarray<const double, nb::shape<3>, nb::device::cpu>;
using Vec3Out = nb::ndarray<nb::numpy, double, nb::shape<3>>;

Vec3 to_vec3(const Vec3In& a) { return {a(0), a(1), a(2)}; }

Vec3Out to_numpy(const Vec3& v) {
  double* d = new double[3]{v.x, v.y, v.z};
  nb::capsule owner(d, [](void* p) noexcept { delete[] static_cast<double*>(p); });
  return Vec3Out(d, {3}, owner);
}

gf::dem::ContactOptions options_from(const std::string& rolling, bool tangential_damping, bool limit_force,
                                     const std::string& coulomb_cap, double eta_r, bool torsion_torque) {
  gf::dem::ContactOptions o;
  o.rolling = gf::dem::rolling_model_from_name("dem.rolling_friction", rolling);
  o.tangential_damping = tangential_damping;
  o.limit_force = limit_force;
  o.coulomb_cap = gf::dem::coulomb_cap_from_name("dem.coulomb_cap", coulomb_cap);
  if (!(eta_r >= 0.0)) throw gf::core::InputError("dem.eta_r", gf::core::to_str(eta_r), ">= 0", "-");
  o.eta_r = eta_r;
  o.torsion_torque = torsion_torque;
  return o;
}

nb::dict to_dict(const gf::dem::SingleContact& c) {
  nb::dict d;
  d["touching"] = c.touching;
  d["delta_n"] = c.delta_n;
  d["n"] = to_numpy(c.n);
  d["F_n"] = c.F_n;
  d["F_i"] = to_numpy(c.F_i);
  d["T_i"] = to_numpy(c.T_i);
  d["T_j"] = to_numpy(c.T_j);
  d["xi"] = to_numpy(c.xi);
  d["M"] = to_numpy(c.M);
  return d;
}

}  // namespace

void bind_dem(nb::module_& m) {
  // Material, MaterialPair, Materials and ContactOptions are bound once, in
  // bind_sim.cpp, with the configuration structs; the functions below take them.
  m.def(
      "contact_sphere_sphere",
      [](const gf::dem::Materials& mat, Vec3In x_i, Vec3In v_i, Vec3In omega_i, double r_i, double m_i, int type_i,
         Vec3In x_j, Vec3In v_j, Vec3In omega_j, double r_j, double m_j, int type_j, Vec3In xi, Vec3In M, double dt,
         bool update, const std::string& rolling_friction, bool tangential_damping, bool limit_force,
         const std::string& coulomb_cap, double eta_r, bool torsion_torque) {
        const gf::dem::SphereState a{to_vec3(x_i), to_vec3(v_i), to_vec3(omega_i), r_i, m_i, type_i};
        const gf::dem::SphereState b{to_vec3(x_j), to_vec3(v_j), to_vec3(omega_j), r_j, m_j, type_j};
        const auto o = options_from(rolling_friction, tangential_damping, limit_force, coulomb_cap, eta_r,
                                    torsion_torque);
        return to_dict(gf::dem::sphere_sphere_contact(mat, o, a, b, to_vec3(xi), to_vec3(M), dt, update));
      },
      nb::arg("materials"), nb::arg("x_i"), nb::arg("v_i"), nb::arg("omega_i"), nb::arg("r_i"), nb::arg("m_i"),
      nb::arg("type_i"), nb::arg("x_j"), nb::arg("v_j"), nb::arg("omega_j"), nb::arg("r_j"), nb::arg("m_j"),
      nb::arg("type_j"), nb::kw_only(), nb::arg("xi"), nb::arg("M"), nb::arg("dt"), nb::arg("update") = true,
      nb::arg("rolling_friction") = "epsd2", nb::arg("tangential_damping") = true, nb::arg("limit_force") = false,
      nb::arg("coulomb_cap") = "spring", nb::arg("eta_r") = 0.3, nb::arg("torsion_torque") = false,
      "One Hertz-Mindlin contact of spheres i and j (SI units). Returns a dict: touching, delta_n [m], n (from j "
      "to i), F_n [N], F_i [N] (j gets -F_i), T_i, T_j [N m], and the updated histories xi [m], M [N m].");
  m.def(
      "contact_sphere_wall",
      [](const gf::dem::Materials& mat, Vec3In x_i, Vec3In v_i, Vec3In omega_i, double r_i, double m_i, int type_i,
         Vec3In point, Vec3In normal, int wall_type, Vec3In wall_velocity, Vec3In xi, Vec3In M, double dt,
         bool update, const std::string& rolling_friction, bool tangential_damping, bool limit_force,
         const std::string& coulomb_cap, double eta_r, bool torsion_torque) {
        const gf::dem::SphereState a{to_vec3(x_i), to_vec3(v_i), to_vec3(omega_i), r_i, m_i, type_i};
        const auto o = options_from(rolling_friction, tangential_damping, limit_force, coulomb_cap, eta_r,
                                    torsion_torque);
        return to_dict(gf::dem::sphere_plane_contact(mat, o, a, to_vec3(point), to_vec3(normal), wall_type,
                                                     to_vec3(wall_velocity), to_vec3(xi), to_vec3(M), dt, update));
      },
      nb::arg("materials"), nb::arg("x_i"), nb::arg("v_i"), nb::arg("omega_i"), nb::arg("r_i"), nb::arg("m_i"),
      nb::arg("type_i"), nb::arg("point"), nb::arg("normal"), nb::arg("wall_type"), nb::arg("wall_velocity"),
      nb::kw_only(), nb::arg("xi"), nb::arg("M"), nb::arg("dt"), nb::arg("update") = true,
      nb::arg("rolling_friction") = "epsd2", nb::arg("tangential_damping") = true, nb::arg("limit_force") = false,
      nb::arg("coulomb_cap") = "spring", nb::arg("eta_r") = 0.3, nb::arg("torsion_torque") = false,
      "One Hertz-Mindlin contact of sphere i with a plane wall (one-sided, acting along its normal); the lever "
      "arm is r - delta_n/2 as in LIGGGHTS 3.8. Same dict as contact_sphere_sphere (T_j is zero).");
}
