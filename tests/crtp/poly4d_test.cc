// Poly4d pieces: the 132-byte layout (against cflib trajectory_memory.py Poly4D.pack run in
// Python), evaluation as firmware pptraj.c does it (against hand-computed values), and the fit
// (error at dense times on real trajectories, continuity, the memory capacity refusal).

#include "skein/crtp/poly4d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "expect_throw.h"

namespace skein::crtp {
namespace {

// cflib: Poly4D(1.5, x=Poly([1..8]), y=Poly([0.5, 0, 0, 0, 0, 0, 0, -1]),
// z=Poly([-1, 0.25, 0, 0, 0, 0, 0, 0]), yaw=Poly([0, 0, 0, 0, 0, 0, 0, 0.125])).pack().hex()
const char* const kCflibPieceHex =
    "0000803F0000004000004040000080400000A0400000C0400000E040000000410000003F0000000000000000"
    "00000000000000000000000000000000000080BF000080BF0000803E00000000000000000000000000000000"
    "0000000000000000000000000000000000000000000000000000000000000000000000000000003E0000C03F";

Poly4dPiece CflibPiece() {
  Poly4dPiece p;
  p.x = {1, 2, 3, 4, 5, 6, 7, 8};
  p.y = {0.5f, 0, 0, 0, 0, 0, 0, -1};
  p.z = {-1, 0.25f, 0, 0, 0, 0, 0, 0};
  p.yaw = {0, 0, 0, 0, 0, 0, 0, 0.125f};
  p.duration_s = 1.5f;
  return p;
}

TEST(CrtpPoly4dTest, CapacityIs31PiecesOf132Bytes) {
  EXPECT_EQ(kPoly4dPieceBytes, 132u);
  EXPECT_EQ(kTrajectoryMemoryBytes, 4096u);
  EXPECT_EQ(kMaxPoly4dPieces, 31u);
}

TEST(CrtpPoly4dTest, SerialisesLikeCflibAndBack) {
  const std::vector<Poly4dPiece> pieces = {CflibPiece()};
  const auto bytes = SerializePoly4d(pieces);
  EXPECT_EQ(ToHex(bytes), kCflibPieceHex);
  const auto back = DeserializePoly4d(FromHex(kCflibPieceHex));
  EXPECT_EQ(back, pieces);
  EXPECT_EQ(SerializePoly4d(back), bytes);  // byte-equal
}

TEST(CrtpPoly4dTest, FullMemoryFitsAndOneMoreDoesNot) {
  const std::vector<Poly4dPiece> full(kMaxPoly4dPieces, CflibPiece());
  const auto bytes = SerializePoly4d(full);
  EXPECT_EQ(bytes.size(), 31u * 132u);
  EXPECT_EQ(DeserializePoly4d(bytes), full);
  const std::vector<Poly4dPiece> over(kMaxPoly4dPieces + 1, CflibPiece());
  EXPECT_THROW_MATCHING(SerializePoly4d(over), std::length_error, "4096-byte");
  EXPECT_THROW_MATCHING(DeserializePoly4d(std::vector<std::uint8_t>(131)), MalformedPacket,
                        "not a multiple of 132");
}

TEST(CrtpPoly4dTest, EvaluatesAsTheFirmware) {
  // x(t) = 1 + 2t + ... + 8t^7 at t = 0.5, by hand: 3.921875; x' = 14.5625; x'' = 71.625;
  // x''' = 384 (all exact in float).
  Poly4dPiece p;
  p.x = {1, 2, 3, 4, 5, 6, 7, 8};
  p.duration_s = 1.0f;
  const Poly4dEval e = EvaluatePoly4d(p, 0.5f);
  EXPECT_EQ(e.p_m[0], 3.921875f);
  EXPECT_EQ(e.v_m_s[0], 14.5625f);
  EXPECT_EQ(e.a_m_s2[0], 71.625f);
  EXPECT_EQ(e.jerk_m_s3[0], 384.0f);
  EXPECT_EQ(e.p_m[1], 0.0f);

  // x = t^3, yaw = 0.5 t at t = 0: z_body = (0, 0, 1), x_body = (1, 0, 0), y_body = (0, 1, 0);
  // h_w = jerk / 9.81 = (6 / 9.81, 0, 0); omega = (-h.y_body, h.x_body, z_body.z * yaw').
  Poly4dPiece q;
  q.x = {0, 0, 0, 1, 0, 0, 0, 0};
  q.yaw = {0, 0.5f, 0, 0, 0, 0, 0, 0};
  q.duration_s = 1.0f;
  const Poly4dEval f = EvaluatePoly4d(q, 0.0f);
  EXPECT_FLOAT_EQ(f.omega_rad_s[0], 0.0f);
  EXPECT_FLOAT_EQ(f.omega_rad_s[1], 6.0f / 9.81f);
  EXPECT_FLOAT_EQ(f.omega_rad_s[2], 0.5f);
  EXPECT_EQ(f.yaw_rad, 0.0f);
}

TEST(CrtpPoly4dTest, PiecewisePicksThePieceAndHoldsTheEnd) {
  // Given x = t on [0, 1], then x = 1 + 2t on [0, 2].
  Poly4dPiece a;
  a.x = {0, 1, 0, 0, 0, 0, 0, 0};
  a.duration_s = 1.0f;
  Poly4dPiece b;
  b.x = {1, 2, 0, 0, 0, 0, 0, 0};
  b.duration_s = 2.0f;
  const std::vector<Poly4dPiece> pieces = {a, b};
  EXPECT_EQ(EvaluatePiecewise(pieces, 0.5f).p_m[0], 0.5f);
  EXPECT_EQ(EvaluatePiecewise(pieces, 1.0f).p_m[0], 1.0f);  // t <= duration: still piece 0
  EXPECT_EQ(EvaluatePiecewise(pieces, 1.0f).v_m_s[0], 1.0f);
  EXPECT_EQ(EvaluatePiecewise(pieces, 2.0f).p_m[0], 3.0f);
  EXPECT_EQ(EvaluatePiecewise(pieces, 2.0f).v_m_s[0], 2.0f);
  const Poly4dEval end = EvaluatePiecewise(pieces, 10.0f);  // past the end: hold, v = 0
  EXPECT_EQ(end.p_m[0], 5.0f);
  EXPECT_EQ(end.v_m_s[0], 0.0f);
}

struct Samples {
  std::vector<double> t_s;
  std::vector<std::array<double, 3>> p_m;
};

template <class F>
Samples Sample(double duration_s, double rate_hz, F f) {
  Samples s;
  const auto n = static_cast<int>(std::lround(duration_s * rate_hz));
  for (int i = 0; i <= n; ++i) {
    const double t = duration_s * i / n;
    s.t_s.push_back(t);
    s.p_m.push_back(f(t));
  }
  return s;
}

// A full circle of radius 1 m at 1 rad/s, 1 m up, climbing 0.1 m/s.
std::array<double, 3> Circle(double t) { return {std::cos(t), std::sin(t), 1.0 + 0.1 * t}; }

double MaxDenseError(const std::vector<Poly4dPiece>& pieces, double duration_s,
                     std::array<double, 3> (*f)(double)) {
  double worst = 0.0;
  for (int i = 0; i <= 20000; ++i) {
    const double t = duration_s * i / 20000;
    const auto p = EvaluatePiecewise(pieces, static_cast<float>(t)).p_m;
    const auto q = f(t);
    worst = std::max(worst, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
  }
  return worst;
}

TEST(CrtpPoly4dTest, FitsACircleWithinTheBoundAtDenseTimes) {
  // Given a circle sampled at 20 Hz and a 1 mm bound.
  const double duration_s = 2 * std::numbers::pi;
  const Samples s = Sample(duration_s, 20.0, Circle);
  const Poly4dFit fit = FitPoly4d(s.t_s, s.p_m, 1e-3);
  // Then it fits in memory, reports an error within the bound, and flies within it between the
  // samples too (evaluated 20000 times as the firmware would).
  EXPECT_GT(fit.pieces.size(), 1u);
  EXPECT_LE(fit.pieces.size(), kMaxPoly4dPieces);
  EXPECT_LE(fit.max_error_m, 1e-3);
  EXPECT_LE(MaxDenseError(fit.pieces, duration_s, Circle), 1e-3);
  double total_s = 0.0;
  for (const auto& piece : fit.pieces) total_s += piece.duration_s;
  EXPECT_NEAR(total_s, duration_s, 1e-5);

  // Position, velocity and acceleration are continuous at each joint (up to float rounding).
  for (std::size_t k = 0; k + 1 < fit.pieces.size(); ++k) {
    const Poly4dEval end = EvaluatePoly4d(fit.pieces[k], fit.pieces[k].duration_s);
    const Poly4dEval start = EvaluatePoly4d(fit.pieces[k + 1], 0.0f);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      EXPECT_NEAR(end.p_m[axis], start.p_m[axis], 1e-5) << "joint " << k;
      EXPECT_NEAR(end.v_m_s[axis], start.v_m_s[axis], 1e-4) << "joint " << k;
      EXPECT_NEAR(end.a_m_s2[axis], start.a_m_s2[axis], 1e-3) << "joint " << k;
    }
  }
}

TEST(CrtpPoly4dTest, FitsAMinimumJerkMoveWithOnePiece) {
  // A min-jerk move from (0, 0, 0.5) to (2, -1, 1.5) in 3 s is a quintic: one piece is exact.
  const auto min_jerk = [](double t) {
    const double s = t / 3.0;
    const double h = s * s * s * (10 - 15 * s + 6 * s * s);
    return std::array<double, 3>{2.0 * h, -1.0 * h, 0.5 + 1.0 * h};
  };
  const Samples s = Sample(3.0, 50.0, min_jerk);
  const Poly4dFit fit = FitPoly4d(s.t_s, s.p_m, 1e-4);
  EXPECT_EQ(fit.pieces.size(), 1u);
  EXPECT_LT(fit.max_error_m, 1e-5);
}

TEST(CrtpPoly4dTest, RefusesWhatDoesNotFitInMemory) {
  // 60 periods of a 3 Hz, 0.5 m oscillation to 0.1 mm would take far more than 31 pieces.
  const Samples s = Sample(20.0, 100.0, [](double t) {
    return std::array<double, 3>{0.5 * std::sin(2 * std::numbers::pi * 3 * t), 0.0, 1.0};
  });
  EXPECT_THROW_MATCHING(FitPoly4d(s.t_s, s.p_m, 1e-4), TrajectoryCapacityError,
                        "31 poly4d pieces \\(4092 of 4096 trajectory-memory bytes\\) reach");
  // A smaller budget refuses the circle.
  const Samples c = Sample(2 * std::numbers::pi, 20.0, Circle);
  EXPECT_THROW_MATCHING(FitPoly4d(c.t_s, c.p_m, 1e-3, 1), TrajectoryCapacityError, "1 poly4d");
}

TEST(CrtpPoly4dTest, RefusesBadInput) {
  const std::vector<double> t = {0.0, 1.0, 1.0};
  const std::vector<std::array<double, 3>> p(3);
  EXPECT_THROW_MATCHING(FitPoly4d(t, p, 1e-3), std::invalid_argument, "strictly increasing");
  EXPECT_THROW_MATCHING(FitPoly4d(std::vector<double>{0.0, 1.0}, p, 1e-3), std::invalid_argument,
                        "2 times but 3 positions");
  EXPECT_THROW_MATCHING(FitPoly4d(std::vector<double>{0.0, 1.0, 2.0}, p, 0.0),
                        std::invalid_argument, "max_error_m");
  EXPECT_THROW_MATCHING(
      FitPoly4d(std::vector<double>{0.0}, std::vector<std::array<double, 3>>(1), 1e-3),
      std::invalid_argument, "at least 2");
  EXPECT_THROW_MATCHING(FitPoly4d(std::vector<double>{0.0, 1.0, 2.0}, p, 1e-3, 32),
                        std::invalid_argument, "max_pieces");
}

}  // namespace
}  // namespace skein::crtp
