// DemSolver against LIGGGHTS 3.8 on the committed few-particle reference cases
// (tests/reference/liggghts/README.md, findings F1–F8). Each case's
// setup.json is rebuilt as a DemSolver system (materials per type, 0-based;
// planes; frozen particles with kFrozen; the same dt, skin and gravity),
// integrated, and compared with trajectory.csv at every output step.
//
// Measure (as check_model.py): for x, v and ω separately, max over output
// steps, particles and components of |grainflow − LIGGGHTS|, divided by the
// largest magnitude of that quantity in the LIGGGHTS run.
// Tolerance 1e-8: the independent Python model of the README
// reproduces LIGGGHTS to ≤ 3e-13, so an implementation of the same algorithm
// differs from LIGGGHTS only by round-off (different summation order, a
// different but equivalent grouping of products); 1e-8 leaves room for the
// growth of that round-off in the settling heap (cluster cases, 20000 steps of
// many simultaneous contacts), while any wrong convention of F1–F8 misses by
// ≥ 3e-9 (F3 in sphere_wall; all others ≥ 5e-5). Measured (GCC, -O2/-O3):
// ≤ 8e-16 in all five cases. The heap is sensitive to the last bit: writing
// k_t, γ_t as multiples of k_n, γ_n (equal to round-off) gave 7e-9 in
// `cluster`, so a failure just above 1e-8 after a change of the kernel's
// arithmetic points to round-off growth, not to a wrong convention.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dem_test_util.hpp"
#include "mini_json.hpp"

namespace gf::dem::test {
namespace {

const std::string kDir = std::string(GF_TEST_DATA_DIR) + "/liggghts/";

struct RefRow {
  Vec3 x, v, w;
};
// (step, id) -> state at the end of the step.
using RefTable = std::map<std::pair<long, long>, RefRow>;

RefTable read_trajectory(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open " + path);
  std::string line;
  std::getline(f, line);
  if (line.rfind("step,id,x,y,z,vx,vy,vz,wx,wy,wz", 0) != 0) throw std::runtime_error("bad header in " + path);
  RefTable t;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    std::stringstream ss(line);
    std::string cell;
    std::vector<double> c;
    while (std::getline(ss, cell, ',')) c.push_back(std::strtod(cell.c_str(), nullptr));
    if (c.size() < 11) throw std::runtime_error("short row in " + path);
    t[{static_cast<long>(c[0]), static_cast<long>(c[1])}] = {{c[2], c[3], c[4]}, {c[5], c[6], c[7]}, {c[8], c[9], c[10]}};
  }
  return t;
}

Vec3 vec(const Json& a) { return {a[0].number(), a[1].number(), a[2].number()}; }

struct Deviation {
  double x = 0.0, v = 0.0, w = 0.0;  // relative (see header)
  std::int64_t rebuilds = 0;
};

Deviation run_case(const std::string& name, ContactOptions contact = {}) {
  const Json s = Json::parse_file(kDir + name + "/setup.json");
  const RefTable ref = read_trajectory(kDir + name + "/trajectory.csv");

  // Materials: JSON types "1", "2", ... -> 0-based; pair tables [a][b] for a ≤ b.
  std::vector<Material> types;
  const int nt = static_cast<int>(s["materials"].size());
  for (int t = 0; t < nt; ++t) {
    const Json& m = s["materials"][std::to_string(t + 1)];
    types.push_back({"type" + std::to_string(t + 1), m["density"].number(), m["youngs_modulus"].number(),
                     m["poisson_ratio"].number()});
  }
  std::vector<MaterialPair> pairs;
  const Json& pt = s["pair"];
  for (int a = 0; a < nt; ++a)
    for (int b = a; b < nt; ++b)
      pairs.push_back({a, b, pt["restitution"][a][b].number(), pt["friction"][a][b].number(),
                       pt["rolling_friction"][a][b].number()});

  DemConfig cfg;
  cfg.dt = s["dt"].number();
  cfg.gravity = vec(s["gravity"]);
  cfg.skin = s["liggghts"]["skin"].number();
  cfg.materials = Materials(types, pairs);
  cfg.contact = contact;
  const std::string roll = s.has("rolling_model") ? s["rolling_model"].str : "epsd2";
  cfg.contact.rolling = roll == "cdt" ? RollingModel::cdt : RollingModel::epsd2;

  parallel::Decomposition decomp;
  parallel::Comm comm;
  DemSolver solver(cfg, decomp, comm);
  ParticleStore& p = solver.particles();
  for (const Json& q : s["particles"].arr) {
    const int t = static_cast<int>(q["type"].number()) - 1;
    const double r = q["radius"].number();
    const double m = 4.0 * kPiT / 3.0 * r * r * r * types[t].density;
    p.add(static_cast<std::int64_t>(q["id"].number()), t, r, m, vec(q["position"]), vec(q["velocity"]),
          vec(q["angular_velocity"]), q["frozen"].b ? kFrozen : 0);
  }
  for (const Json& w : s["walls"].arr) {
    if (w["kind"].str != "plane") throw std::runtime_error("unsupported wall kind " + w["kind"].str);
    solver.add_plane_wall(vec(w["point"]), vec(w["normal"]), static_cast<int>(w["type"].number()) - 1);
  }
  solver.setup();

  // Scale of each quantity: its largest magnitude over the reference run.
  double sx = 0.0, sv = 0.0, sw = 0.0;
  for (const auto& [key, r] : ref)
    for (int d = 0; d < 3; ++d) {
      sx = std::max(sx, std::fabs(r.x[d]));
      sv = std::max(sv, std::fabs(r.v[d]));
      sw = std::max(sw, std::fabs(r.w[d]));
    }
  Deviation dev;
  const long steps = static_cast<long>(s["steps"].number());
  const long every = static_cast<long>(s["output_every"].number());
  for (long k = 1; k <= steps; ++k) {
    solver.step();
    if (k % every) continue;
    for (int i = 0; i < p.n_local; ++i) {
      const auto it = ref.find({k, static_cast<long>(p.id[i])});
      if (it == ref.end()) throw std::runtime_error("no reference row for step " + std::to_string(k));
      for (int d = 0; d < 3; ++d) {
        dev.x = std::max(dev.x, std::fabs(p.x[i][d] - it->second.x[d]) / sx);
        dev.v = std::max(dev.v, std::fabs(p.v[i][d] - it->second.v[d]) / sv);
        dev.w = std::max(dev.w, std::fabs(p.omega[i][d] - it->second.w[d]) / sw);
      }
    }
  }
  dev.rebuilds = solver.rebuild_count();
  std::printf("[ liggghts ] %-14s max relative deviation: x %.2e  v %.2e  w %.2e  (list builds %lld)\n",
              name.c_str(), dev.x, dev.v, dev.w, static_cast<long long>(dev.rebuilds));
  return dev;
}

constexpr double kTol = 1e-8;  // see the header for why

void expect_agrees(const std::string& name) {
  const Deviation d = run_case(name);
  EXPECT_LE(d.x, kTol) << name << ": positions";
  EXPECT_LE(d.v, kTol) << name << ": velocities";
  EXPECT_LE(d.w, kTol) << name << ": angular velocities";
}

TEST(DemLiggghts, SphereSphereObliqueImpact) { expect_agrees("sphere_sphere"); }
TEST(DemLiggghts, SphereWallBouncesThenRolls) { expect_agrees("sphere_wall"); }
TEST(DemLiggghts, SphereHitsFrozenSphere) { expect_agrees("frozen"); }
TEST(DemLiggghts, ClusterSettlesOnPlaneEpsd2) { expect_agrees("cluster"); }
TEST(DemLiggghts, ClusterSettlesOnPlaneCdt) { expect_agrees("cluster_cdt"); }

}  // namespace
}  // namespace gf::dem::test

namespace gf::dem::test {
namespace {

// The documented convention (docs/theory/contact.md §1.10: reset the pair history when
// the contact opens), history_lifetime = contact, is a different model: in
// `cluster` pair (5,8) re-touches before the list rebuild, and LIGGGHTS keeps
// its stale history (README F5; check_model.py's reset switch misses by
// 5.4e-2 in v). The option must reproduce that departure, not LIGGGHTS.
TEST(DemLiggghts, HistoryLifetimeContactIsTheSpecConvention) {
  ContactOptions o;
  o.history_lifetime = HistoryLifetime::contact;
  const Deviation d = run_case("cluster", o);
  EXPECT_GT(d.v, 1e-3);
  EXPECT_LT(d.v, 1.0);  // the same heap, just a different contact history
}

}  // namespace
}  // namespace gf::dem::test
