#pragma once
/// @file
/// Poly4d trajectory pieces for the high-level commander: the 132-byte memory layout, evaluation
/// as the firmware does it (pptraj.c), and fitting 7th-order pieces to a sampled path.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "skein/crtp/memory.h"

namespace skein::crtp {

/// Coefficients per axis (firmware pptraj.h PP_SIZE = PP_DEGREE + 1 = 8).
inline constexpr std::size_t kPoly4dCoefficients = 8;
/// One piece in memory: 4 x 8 f32 coefficients, then the f32 duration (struct poly4d; cflib
/// trajectory_memory.py Poly4D.pack).
inline constexpr std::size_t kPoly4dPieceBytes = (4 * kPoly4dCoefficients + 1) * sizeof(float);
static_assert(kPoly4dPieceBytes == 132);
/// Pieces that fit in the trajectory memory (31; firmware comment "4k allows us to store 31").
inline constexpr std::size_t kMaxPoly4dPieces = kTrajectoryMemoryBytes / kPoly4dPieceBytes;

/// One piece: p(t) = sum_i c[i] t^i for 0 <= t <= duration_s, ascending powers (c[0] is the
/// constant term), t in seconds from the start of the piece.
struct Poly4dPiece {
  using Poly = std::array<float, kPoly4dCoefficients>;
  Poly x{};    ///< m
  Poly y{};    ///< m
  Poly z{};    ///< m
  Poly yaw{};  ///< rad
  float duration_s = 0.0f;
  friend bool operator==(const Poly4dPiece&, const Poly4dPiece&) = default;
};

/// Pieces back to back, little-endian f32: x[0..7], y[0..7], z[0..7], yaw[0..7], duration.
/// @throws std::length_error if they exceed kTrajectoryMemoryBytes.
std::vector<std::uint8_t> SerializePoly4d(std::span<const Poly4dPiece> pieces);
/// @throws MalformedPacket if the size is not a multiple of kPoly4dPieceBytes.
std::vector<Poly4dPiece> DeserializePoly4d(std::span<const std::uint8_t> bytes);

/// What the firmware's traj_eval holds: the flat outputs and the body rates they imply.
struct Poly4dEval {
  std::array<float, 3> p_m{};
  std::array<float, 3> v_m_s{};
  std::array<float, 3> a_m_s2{};
  std::array<float, 3> jerk_m_s3{};
  std::array<float, 3> omega_rad_s{};  ///< body rates from differential flatness
  float yaw_rad = 0.0f;
  friend bool operator==(const Poly4dEval&, const Poly4dEval&) = default;
};

/// One piece at `t_s` (no clamping), in float arithmetic and the order of firmware pptraj.c
/// poly4d_eval: Horner's rule for each derivative; z_body = normalise(acc + (0, 0, 9.81));
/// omega from the jerk orthogonal to z_body divided by |thrust|, omega_z = z_body.z * dyaw/dt.
Poly4dEval EvaluatePoly4d(const Poly4dPiece& piece, float t_s);
/// A trajectory started at t = 0 with time scale 1 and no shift (pptraj.c piecewise_eval): the
/// first piece with t <= its duration (t measured from its start); past the end, the last point
/// with zero velocity, acceleration, jerk and omega. @pre !pieces.empty().
Poly4dEval EvaluatePiecewise(std::span<const Poly4dPiece> pieces, float t_s);

/// The sampled path needs more pieces than allowed (by default, than the memory holds).
class TrajectoryCapacityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Poly4dFit {
  std::vector<Poly4dPiece> pieces;  ///< yaw polynomials are zero
  double max_error_m = 0.0;  ///< max |p(t_j) - p_j| over the samples, as the firmware evaluates
};

/// Fits 7th-order pieces to positions `p_m` sampled at increasing times `t_s` (the trajectory
/// starts at t_s.front()). Each pass solves one equality-constrained least-squares problem over
/// all pieces (value, velocity and acceleration continuous at every joint; a 1e-9 ridge keeps
/// sparsely sampled pieces well posed), rounds the coefficients to float, measures the error at
/// the samples with the firmware's evaluation, and splits the worst piece in half until the
/// error is at most `max_error_m`.
/// @throws std::invalid_argument for mismatched sizes, fewer than 2 samples, non-increasing or
/// non-finite times, non-finite positions, or max_error_m <= 0.
/// @throws TrajectoryCapacityError if `max_pieces` pieces (at most kMaxPoly4dPieces) do not meet
/// the bound; the message gives the error they reach.
Poly4dFit FitPoly4d(std::span<const double> t_s, std::span<const std::array<double, 3>> p_m,
                    double max_error_m, std::size_t max_pieces = kMaxPoly4dPieces);

}  // namespace skein::crtp
