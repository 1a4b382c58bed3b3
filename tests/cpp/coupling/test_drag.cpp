// Drag laws (docs/theory/drag.md §5) against the isolated-sphere terminal velocities of
// docs/settling.md §6, their dilute limits (§9.10), the Gidaspow jump (§9.5),
// Ergun's packed-bed pressure drop (§5.4) and the registry's refusal of unknown names.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "coupling_test_util.hpp"
#include "grainflow/core/error.hpp"
#include "grainflow/coupling/drag/drag_law.hpp"

using namespace gf::coupling;
using namespace gf::coupling::test;
using drag::DragInput;
using drag::DragLaw;

namespace {

DragInput input(double d, double w, double alpha = 1.0) { return {d, w, alpha, kRhoF, kMu}; }

// Terminal velocities from rest at α_f = 1 in fluid at rest: roots of K_p(w) w = F_net.
std::vector<double> terminal(DragLaw law, double d, double F_net) {
  return all_roots([&](double w) { return drag::drag_K(law, input(d, w)) * w - F_net; }, 1e-7, 20.0);
}

const double kD[8] = {0.1e-3, 0.5e-3, 1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3};

struct Column {
  DragLaw law;
  const char* v[8];
};

// docs/settling.md §6 H1 (buoyancy included), columns SN (cap), Di Felice, Gidaspow CFDEM,
// Gidaspow Eq. 2.22, KH CFDEM, KH printed (lowest root = from rest), Beetstra; as printed.
const Column kH1[] = {
    {DragLaw::schiller_naumann, {"0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"}},
    {DragLaw::di_felice, {"0.006922", "0.06822", "0.1341", "0.2323", "0.3079", "0.3713", "0.4268", "0.4767"}},
    {DragLaw::gidaspow_cfdem, {"0.007294", "0.07344", "0.1459", "0.2674", "0.3739", "0.4720", "0.5644", "0.6527"}},
    {DragLaw::gidaspow, {"0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"}},
    {DragLaw::wen_yu, {"0.007294", "0.07344", "0.1459", "0.2674", "0.3657", "0.4223", "0.4722", "0.5172"}},
    {DragLaw::koch_hill_cfdem, {"0.007893", "0.07548", "0.1238", "0.1846", "0.2292", "0.2661", "0.2984", "0.3274"}},
    {DragLaw::koch_hill_printed, {"0.008032", "0.02937", "0.03054", "0.1846", "0.2292", "0.2661", "0.2984", "0.3274"}},
    {DragLaw::beetstra, {"0.00769", "0.07204", "0.1297", "0.2130", "0.2780", "0.3334", "0.3826", "0.4273"}},
};
// H2 (no buoyancy, as the dissertation ran).
const Column kH2[] = {
    {DragLaw::schiller_naumann, {"0.01168", "0.1042", "0.2019", "0.3654", "0.4722", "0.5452", "0.6096", "0.6678"}},
    {DragLaw::di_felice, {"0.01097", "0.0969", "0.1838", "0.3109", "0.4083", "0.4898", "0.5611", "0.6253"}},
    {DragLaw::gidaspow_cfdem, {"0.01168", "0.1042", "0.2019", "0.3654", "0.5090", "0.6415", "0.7664", "0.8857"}},
    {DragLaw::gidaspow, {"0.01168", "0.1042", "0.2019", "0.3654", "0.4722", "0.5452", "0.6096", "0.6678"}},
    {DragLaw::koch_hill_cfdem, {"0.01287", "0.1026", "0.1628", "0.2399", "0.2969", "0.3443", "0.3858", "0.4232"}},
    {DragLaw::koch_hill_printed, {"0.01302", "0.03536", "0.03634", "0.2399", "0.2969", "0.3443", "0.3858", "0.4232"}},
    {DragLaw::beetstra, {"0.0124", "0.09995", "0.1748", "0.2829", "0.3672", "0.4391", "0.5029", "0.5610"}},
};

void check_table(const Column* cols, std::size_t ncol, bool buoyancy) {
  for (std::size_t c = 0; c < ncol; ++c) {
    for (int i = 0; i < 8; ++i) {
      const double d = kD[i];
      const double F_net = (buoyancy ? kRhoP - kRhoF : kRhoP) * sphere_volume(d) * kG;
      const auto roots = terminal(cols[c].law, d, F_net);
      ASSERT_FALSE(roots.empty()) << drag::drag_law_name(cols[c].law) << " d = " << d;
      const double ref = std::stod(cols[c].v[i]);
      // Tolerance: the table's printed digits (half a unit of the last digit), docs/settling.md §6.
      EXPECT_NEAR(roots.front(), ref, half_last_digit(cols[c].v[i]))
          << drag::drag_law_name(cols[c].law) << " d = " << d * 1e3 << " mm, " << roots.size() << " roots";
    }
  }
}

}  // namespace

TEST(Drag, TerminalVelocityH1BuoyancyIncluded) { check_table(kH1, std::size(kH1), true); }
TEST(Drag, TerminalVelocityH2NoBuoyancy) { check_table(kH2, std::size(kH2), false); }

// The printed Koch–Hill has two equilibria where the table lists two (docs/settling.md §6):
// 1 mm H1: 0.03054 and 0.1238; 0.5 and 1 mm H2: (0.03536, 0.1026), (0.03634, 0.1628).
// Between them lies the unstable root-free jump at Re = 40, so the roots are the
// sign changes of K w − F_net; the discontinuity itself shows up as an extra sign change.
TEST(Drag, KochHillPrintedHasTwoStableRoots) {
  struct Case { double d; bool buoy; const char* lo; const char* hi; };
  const Case cases[] = {{1e-3, true, "0.03054", "0.1238"}, {0.5e-3, false, "0.03536", "0.1026"},
                        {1e-3, false, "0.03634", "0.1628"}};
  for (const auto& c : cases) {
    const double F_net = (c.buoy ? kRhoP - kRhoF : kRhoP) * sphere_volume(c.d) * kG;
    const auto r = terminal(DragLaw::koch_hill_printed, c.d, F_net);
    ASSERT_GE(r.size(), 2u);
    EXPECT_NEAR(r.front(), std::stod(c.lo), half_last_digit(c.lo));
    EXPECT_NEAR(r.back(), std::stod(c.hi), half_last_digit(c.hi));
    // Every sign change other than the two equilibria sits at the Re = 40 jump.
    for (std::size_t k = 1; k + 1 < r.size(); ++k) EXPECT_NEAR(r[k] * c.d / kNu, 40.0, 1e-6);
  }
}

// Ergun at α_f = 1 keeps only its inertial term, K = 1.75 V_p ρ |w|/d (docs/theory/drag.md §5.4), so
// the terminal velocity is analytic: w = √(F_net d/(1.75 V_p ρ_f)).
TEST(Drag, ErgunTerminalVelocityAnalytic) {
  for (double d : kD) {
    const double F_net = (kRhoP - kRhoF) * sphere_volume(d) * kG;
    const auto r = terminal(DragLaw::ergun, d, F_net);
    ASSERT_EQ(r.size(), 1u);
    const double w = std::sqrt(F_net * d / (1.75 * sphere_volume(d) * kRhoF));
    EXPECT_NEAR(r[0], w, 1e-12 * w);  // bisection to machine precision
  }
}

// Ergun (1952) pressure drop of a packed bed, −dp/dx = 150 α_p² μ U/(α_f³ d²) + 1.75 α_p ρ U²/(α_f³ d),
// from the per-particle coefficient: n_p K_p w = −α_f dp/dx per unit volume, n_p = α_p/V_p,
// U = α_f w (docs/theory/drag.md §5.4). Both sides are algebraically identical: round-off tolerance.
TEST(Drag, ErgunPackedBedPressureDrop) {
  for (double alpha : {0.36, 0.4, 0.45, 0.5}) {
    for (double U : {1e-4, 1e-3, 1e-2, 0.1}) {
      const double d = 1e-3, w = U / alpha, ap = 1.0 - alpha;
      const double K = drag::drag_K(DragLaw::ergun, input(d, w, alpha));
      const double dpdx_model = ap / sphere_volume(d) * K * w / alpha;
      const double dpdx_ergun = 150.0 * ap * ap * kMu * U / (alpha * alpha * alpha * d * d) +
                                1.75 * ap * kRhoF * U * U / (alpha * alpha * alpha * d);
      EXPECT_NEAR(dpdx_model, dpdx_ergun, 1e-13 * dpdx_ergun) << alpha << " " << U;
      // Gidaspow is Ergun below α_f = 0.8.
      EXPECT_DOUBLE_EQ(drag::drag_K(DragLaw::gidaspow, input(d, w, alpha)), K);
      EXPECT_DOUBLE_EQ(drag::drag_K(DragLaw::gidaspow_cfdem, input(d, w, alpha)), K);
    }
  }
}

// Dilute limits (docs/theory/drag.md §5.1, §5.10).
TEST(Drag, StokesLimit) {
  // K → 3π μ d as Re → 0 for every law that reduces to a single-sphere law; finite at |w| = 0.
  for (DragLaw law : {DragLaw::schiller_naumann, DragLaw::gidaspow, DragLaw::gidaspow_cfdem, DragLaw::wen_yu,
                      DragLaw::koch_hill_cfdem, DragLaw::koch_hill_printed, DragLaw::beetstra}) {
    const double K0 = drag::drag_K(law, input(1e-3, 0.0));
    // Koch–Hill keeps φ ≥ 1e-15 (OpenFOAM SMALL), so its F0 carries 3√(φ/2) = 6.7e-8: tolerance 1e-7.
    EXPECT_NEAR(K0, 3.0 * kPi * kMu * 1e-3, 1e-7 * K0) << drag::drag_law_name(law);
    const double K = drag::drag_K(law, input(1e-3, 1e-9));  // Re = 1e-6: relative excess ~ Re^0.657 or less
    EXPECT_NEAR(K / K0, 1.0, 2e-3) << drag::drag_law_name(law);
  }
  // Di Felice tends to DallaValle: c_D Re → 4.8² = 23.04, i.e. K → (23.04/24) 3π μ d.
  EXPECT_NEAR(drag::drag_K(DragLaw::di_felice, input(1e-3, 0.0)), 23.04 / 24.0 * 3.0 * kPi * kMu * 1e-3, 1e-18);
  // Ergun has no viscous term at α_f = 1 (docs/theory/drag.md §5.4).
  EXPECT_EQ(drag::drag_K(DragLaw::ergun, input(1e-3, 0.0)), 0.0);
}

TEST(Drag, DiluteLimits) {
  for (double Re : {0.1, 1.0, 10.0, 100.0, 500.0, 2000.0, 5000.0}) {
    const double d = 2e-3, w = Re * kNu / d;
    const double KSN = 3.0 * kPi * kMu * d * (1.0 + 0.15 * std::pow(Re, 0.687));  // uncapped SN
    // Di Felice at α_f = 1 is DallaValle: K = (π/8) (0.63 + 4.8/√Re)² ρ d² |w|.
    const double cdv = (0.63 + 4.8 / std::sqrt(Re)) * (0.63 + 4.8 / std::sqrt(Re));
    EXPECT_NEAR(drag::drag_K(DragLaw::di_felice, input(d, w)), kPi / 8 * cdv * kRhoF * d * d * w, 1e-12 * KSN);
    // Gidaspow CFDEM at α_f = 1 is uncapped Schiller–Naumann.
    EXPECT_NEAR(drag::drag_K(DragLaw::gidaspow_cfdem, input(d, w)), KSN, 1e-12 * KSN);
    // Gidaspow (capped) equals Schiller–Naumann with the 0.44 cap away from Re ∈ (990, 1000].
    EXPECT_NEAR(drag::drag_K(DragLaw::gidaspow, input(d, w)), drag::drag_K(DragLaw::schiller_naumann, input(d, w)),
                1e-12 * KSN);
  }
  // Koch–Hill CFDEM: F → 1 + 0.045 Re (½ F3(0) = 0.04525), c_D → 1.09 at large Re (docs/theory/drag.md §5.10).
  const double d = 3e-3;
  for (double Re : {1e4, 1e5}) {
    const double F = drag::drag_K(DragLaw::koch_hill_cfdem, input(d, Re * kNu / d)) / (3 * kPi * kMu * d);
    EXPECT_NEAR(F, 1.0 + 0.5 * (0.0673 + 0.0232) * Re, 1e-7 * F);  // 1e-7: the φ floor, as above
    EXPECT_NEAR(24.0 * F / Re, 1.09, 0.005);  // c_D = 24 F/Re → 1.086; "1.09" is printed with 3 digits
  }
  // The printed Koch–Hill jumps by 16× at Re = 40 for φ → 0: F = 45.2 below, 2.8 above (docs/theory/drag.md §5.7 (a)).
  const double w40 = 40.0 * kNu / d;
  const double F_lo = drag::drag_K(DragLaw::koch_hill_printed, input(d, w40 * (1 - 1e-12))) / (3 * kPi * kMu * d);
  const double F_hi = drag::drag_K(DragLaw::koch_hill_printed, input(d, w40 * (1 + 1e-12))) / (3 * kPi * kMu * d);
  EXPECT_NEAR(F_lo, 45.2, 0.05);  // printed to 3 digits
  EXPECT_NEAR(F_hi, 2.8, 0.05);
}

// Gidaspow's switch at α_f = 0.8 is a jump (docs/theory/drag.md §5.5): at d = 1 mm and Re_{p,α} = 100 Ergun gives
// 1.7× Wen–Yu (printed with 2 digits). Just above 0.8 the law is Wen–Yu, at 0.8 it is Ergun.
TEST(Drag, GidaspowJumpAtSwitch) {
  const double d = 1e-3, a = 0.8, w = 100.0 * kNu / (a * d);
  const double K_ergun = drag::drag_K(DragLaw::gidaspow, input(d, w, a));
  const double K_wy = drag::drag_K(DragLaw::gidaspow, input(d, w, std::nextafter(a, 1.0)));
  EXPECT_DOUBLE_EQ(K_ergun, drag::drag_K(DragLaw::ergun, input(d, w, a)));
  EXPECT_NEAR(K_wy, drag::drag_K(DragLaw::wen_yu, input(d, w, a)), 1e-12 * K_wy);
  EXPECT_NEAR(K_ergun / K_wy, 1.7, 0.05);
  // Each branch on its own is continuous in α_f.
  for (DragLaw law : {DragLaw::wen_yu, DragLaw::ergun, DragLaw::di_felice, DragLaw::koch_hill_cfdem, DragLaw::beetstra}) {
    const double K1 = drag::drag_K(law, input(d, w, 0.6)), K2 = drag::drag_K(law, input(d, w, 0.6 + 1e-9));
    EXPECT_NEAR(K1, K2, 1e-6 * K1) << drag::drag_law_name(law);
  }
}

// Model B = Model A / α_f with the law's clamp (docs/theory/drag.md §5.1, §5.9).
TEST(Drag, ModelBAndClamps) {
  const double d = 1e-3, w = 0.05;
  EXPECT_DOUBLE_EQ(drag::drag_K(DragLaw::di_felice, input(d, w, 0.5), true),
                   drag::drag_K(DragLaw::di_felice, input(d, w, 0.5)) / 0.5);
  // Clamps: Di Felice [0.3, 1], Koch–Hill and Beetstra [0.4, 1], Ergun/Wen–Yu/Gidaspow [0.1, 1].
  EXPECT_EQ(drag::drag_K(DragLaw::di_felice, input(d, w, 0.1)), drag::drag_K(DragLaw::di_felice, input(d, w, 0.3)));
  EXPECT_EQ(drag::drag_K(DragLaw::koch_hill_cfdem, input(d, w, 0.2)),
            drag::drag_K(DragLaw::koch_hill_cfdem, input(d, w, 0.4)));
  EXPECT_EQ(drag::drag_K(DragLaw::beetstra, input(d, w, 0.2)), drag::drag_K(DragLaw::beetstra, input(d, w, 0.4)));
  EXPECT_EQ(drag::drag_K(DragLaw::ergun, input(d, w, 0.05)), drag::drag_K(DragLaw::ergun, input(d, w, 0.1)));
  EXPECT_EQ(drag::drag_K(DragLaw::beetstra, input(d, w, 0.2), true),
            drag::drag_K(DragLaw::beetstra, input(d, w, 0.4)) / 0.4);
}

// Beetstra's dense limit at Re → 0 is the Carman–Kozeny-like 10φ/α² + α²(1 + 1.5√φ) (docs/theory/drag.md §5.8).
TEST(Drag, BeetstraLowReynolds) {
  const double d = 1e-3, a = 0.6, phi = 0.4;
  const double F = drag::drag_K(DragLaw::beetstra, input(d, 0.0, a)) / (3 * kPi * kMu * d * a);
  EXPECT_NEAR(F, 10 * phi / (a * a) + a * a * (1 + 1.5 * std::sqrt(phi)), 1e-12 * F);
}

TEST(Drag, RegistryNamesAndUnknownName) {
  const std::vector<std::string> expect = {"schiller_naumann", "di_felice",  "gidaspow",
                                           "gidaspow_cfdem",   "koch_hill_cfdem", "koch_hill_printed",
                                           "ergun",            "wen_yu",     "beetstra"};
  EXPECT_EQ(drag::drag_law_names(), expect);  // = python DRAG_LAWS
  for (const auto& n : expect) EXPECT_EQ(drag::drag_law_name(drag::drag_law_from_name(n)), n);
  try {
    drag::drag_law_from_name("difelice");
    FAIL() << "unknown name accepted";
  } catch (const gf::core::InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.key(), "coupling.drag");
    EXPECT_NE(m.find("\"beetstra\""), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean \"di_felice\""), std::string::npos) << m;
  }
}
