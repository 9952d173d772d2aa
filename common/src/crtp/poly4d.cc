#include "skein/crtp/poly4d.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <Eigen/Dense>

#include "little_endian_impl.h"

namespace skein::crtp {
namespace {

constexpr std::size_t kDegree = kPoly4dCoefficients - 1;
constexpr float kGravity_m_s2 = 9.81f;  // pptraj.c GRAV

// --- Firmware evaluation (src/modules/src/pptraj.c), float throughout --------------------------

using Vec = std::array<float, 3>;
using Poly = Poly4dPiece::Poly;

float Polyval(const Poly& p, float t) {  // polyval: Horner from the top coefficient
  float x = 0.0f;
  for (std::size_t i = kPoly4dCoefficients; i-- > 0;) x = x * t + p[i];
  return x;
}
void Polyder(Poly& p) {  // polyder, in place
  for (std::size_t i = 1; i <= kDegree; ++i) p[i - 1] = static_cast<float>(i) * p[i];
  p[kDegree] = 0.0f;
}
void Polyder4d(Poly4dPiece& p) {
  Polyder(p.x);
  Polyder(p.y);
  Polyder(p.z);
  Polyder(p.yaw);
}
Vec PolyvalXyz(const Poly4dPiece& p, float t) {
  return {Polyval(p.x, t), Polyval(p.y, t), Polyval(p.z, t)};
}

// math3d.h, same operation order.
float Dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
float Mag(const Vec& v) { return std::sqrt(Dot(v, v)); }
Vec Scale(float s, const Vec& v) { return {s * v[0], s * v[1], s * v[2]}; }
Vec Normalize(const Vec& v) { return Scale(1.0f / Mag(v), v); }
Vec Cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec Sub(const Vec& a, const Vec& b) { return {a[0] + -b[0], a[1] + -b[1], a[2] + -b[2]}; }
Vec OrthUnit(const Vec& a, const Vec& b_unit) { return Sub(a, Scale(Dot(a, b_unit), b_unit)); }

// piecewise_eval's piece selection: the piece index and the time within it.
std::pair<std::size_t, float> LocatePiece(std::span<const Poly4dPiece> pieces, float t) {
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    if (t <= pieces[k].duration_s) return {k, t};
    t -= pieces[k].duration_s;
  }
  return {pieces.size(), t};  // past the end
}

// --- Fitting ---------------------------------------------------------------------------------

constexpr double kRidge = 1e-9;

void CheckFitInput(std::span<const double> t_s, std::span<const std::array<double, 3>> p_m,
                   double max_error_m, std::size_t max_pieces) {
  if (t_s.size() != p_m.size()) {
    throw std::invalid_argument("FitPoly4d: " + std::to_string(t_s.size()) + " times but " +
                                std::to_string(p_m.size()) + " positions");
  }
  if (t_s.size() < 2) throw std::invalid_argument("FitPoly4d: needs at least 2 samples");
  if (!(max_error_m > 0.0) || !std::isfinite(max_error_m)) {
    throw std::invalid_argument("FitPoly4d: max_error_m must be a finite number > 0");
  }
  if (max_pieces == 0 || max_pieces > kMaxPoly4dPieces) {
    throw std::invalid_argument("FitPoly4d: max_pieces must be 1.." +
                                std::to_string(kMaxPoly4dPieces));
  }
  for (std::size_t j = 0; j < t_s.size(); ++j) {
    if (!std::isfinite(t_s[j]) || (j > 0 && !(t_s[j] > t_s[j - 1]))) {
      throw std::invalid_argument("FitPoly4d: times must be finite and strictly increasing (at " +
                                  std::to_string(j) + ")");
    }
    for (const double c : p_m[j]) {
      if (!std::isfinite(c)) {
        throw std::invalid_argument("FitPoly4d: position " + std::to_string(j) + " not finite");
      }
    }
  }
}

// The piece a sample belongs to: the last piece whose start is < t (t on a joint goes to the
// earlier piece, as piecewise_eval picks it).
std::size_t PieceOf(const std::vector<double>& breaks, double t) {
  const auto it = std::lower_bound(breaks.begin() + 1, breaks.end() - 1, t);
  return static_cast<std::size_t>(it - breaks.begin()) - 1;
}

double FallingFactorial(std::size_t i, std::size_t m) {
  double f = 1.0;
  for (std::size_t k = 0; k < m; ++k) f *= static_cast<double>(i - k);
  return f;
}

double Binomial(std::size_t n, std::size_t k) {
  double b = 1.0;
  for (std::size_t i = 1; i <= k; ++i)
    b = b * static_cast<double>(n - k + i) / static_cast<double>(i);
  return b;
}

// One constrained least-squares solve for the given joints. Unknowns per piece: coefficients b_i
// of tau^i with tau = 2 (t - start) / T - 1 in [-1, 1]; monomials there are far better
// conditioned than on [0, 1] (the ridge stays negligible against the data) and any piece duration
// looks the same. They are converted to powers of seconds from the piece start at the end.
std::vector<Poly4dPiece> SolvePieces(const std::vector<double>& breaks, std::span<const double> t_s,
                                     std::span<const std::array<double, 3>> p_m) {
  const std::size_t num_pieces = breaks.size() - 1;
  const std::size_t n = num_pieces * kPoly4dCoefficients;
  const std::size_t num_constraints = 3 * (num_pieces - 1);
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n + num_constraints),
                                              static_cast<Eigen::Index>(n + num_constraints));
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(kkt.rows(), 3);

  std::vector<double> duration(num_pieces);
  for (std::size_t k = 0; k < num_pieces; ++k) duration[k] = breaks[k + 1] - breaks[k];

  Eigen::Matrix<double, kPoly4dCoefficients, 1> row;
  for (std::size_t j = 0; j < t_s.size(); ++j) {
    const std::size_t k = PieceOf(breaks, t_s[j]);
    const double tau = 2.0 * (t_s[j] - breaks[k]) / duration[k] - 1.0;
    double power = 1.0;
    for (std::size_t i = 0; i < kPoly4dCoefficients; ++i, power *= tau) {
      row(static_cast<Eigen::Index>(i)) = power;
    }
    const auto at = static_cast<Eigen::Index>(k * kPoly4dCoefficients);
    kkt.block<kPoly4dCoefficients, kPoly4dCoefficients>(at, at) += row * row.transpose();
    for (Eigen::Index axis = 0; axis < 3; ++axis) {
      rhs.block<kPoly4dCoefficients, 1>(at, axis) += row * p_m[j][static_cast<std::size_t>(axis)];
    }
  }
  const double ridge = kRidge * static_cast<double>(t_s.size());
  for (std::size_t i = 0; i < n; ++i) {
    kkt(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) += ridge;
  }

  // Joint k/k+1, derivative order m, scaled by (T_k / 2)^m: the end of piece k (tau = 1),
  // sum_i i!/(i-m)! b_k,i, equals the start of piece k+1 (tau = -1),
  // (T_k / T_k+1)^m sum_i i!/(i-m)! (-1)^(i-m) b_k+1,i.
  for (std::size_t k = 0; k + 1 < num_pieces; ++k) {
    const double ratio = duration[k] / duration[k + 1];
    for (std::size_t m = 0; m < 3; ++m) {
      const auto c = static_cast<Eigen::Index>(n + 3 * k + m);
      const double next_scale = std::pow(ratio, static_cast<double>(m));
      for (std::size_t i = m; i < kPoly4dCoefficients; ++i) {
        const auto here = static_cast<Eigen::Index>(k * kPoly4dCoefficients + i);
        const auto next = static_cast<Eigen::Index>((k + 1) * kPoly4dCoefficients + i);
        const double sign = (i - m) % 2 == 0 ? 1.0 : -1.0;
        kkt(c, here) = kkt(here, c) = FallingFactorial(i, m);
        kkt(c, next) = kkt(next, c) = -next_scale * sign * FallingFactorial(i, m);
      }
    }
  }

  const Eigen::MatrixXd solution = kkt.partialPivLu().solve(rhs);
  std::vector<Poly4dPiece> pieces(num_pieces);
  for (std::size_t k = 0; k < num_pieces; ++k) {
    Poly4dPiece& piece = pieces[k];
    piece.duration_s = static_cast<float>(duration[k]);
    const std::array<Poly*, 3> axes = {&piece.x, &piece.y, &piece.z};
    // (alpha t - 1)^i = sum_j C(i, j) alpha^j t^j (-1)^(i-j), alpha = 2 / T.
    const double alpha = 2.0 / duration[k];
    for (std::size_t axis = 0; axis < 3; ++axis) {
      for (std::size_t j = 0; j < kPoly4dCoefficients; ++j) {
        double c = 0.0;
        for (std::size_t i = j; i < kPoly4dCoefficients; ++i) {
          const double b = solution(static_cast<Eigen::Index>(k * kPoly4dCoefficients + i),
                                    static_cast<Eigen::Index>(axis));
          c += ((i - j) % 2 == 0 ? 1.0 : -1.0) * Binomial(i, j) * b;
        }
        (*axes[axis])[j] = static_cast<float>(c * std::pow(alpha, static_cast<double>(j)));
      }
    }
  }
  return pieces;
}

// The error at each sample as the firmware would fly it; returns the max and fills per piece.
double MeasureError(const std::vector<Poly4dPiece>& pieces, const std::vector<double>& breaks,
                    std::span<const double> t_s, std::span<const std::array<double, 3>> p_m,
                    std::vector<double>* piece_error) {
  piece_error->assign(pieces.size(), 0.0);
  double worst = 0.0;
  for (std::size_t j = 0; j < t_s.size(); ++j) {
    const Vec p = EvaluatePiecewise(pieces, static_cast<float>(t_s[j] - t_s.front())).p_m;
    double e2 = 0.0;
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const double d = static_cast<double>(p[axis]) - p_m[j][axis];
      e2 += d * d;
    }
    const double e = std::sqrt(e2);
    double& slot = (*piece_error)[PieceOf(breaks, t_s[j])];
    slot = std::max(slot, e);
    worst = std::max(worst, e);
  }
  return worst;
}

}  // namespace

std::vector<std::uint8_t> SerializePoly4d(std::span<const Poly4dPiece> pieces) {
  if (pieces.size() * kPoly4dPieceBytes > kTrajectoryMemoryBytes) {
    throw std::length_error(std::to_string(pieces.size()) + " poly4d pieces exceed the " +
                            std::to_string(kTrajectoryMemoryBytes) + "-byte trajectory memory");
  }
  std::vector<std::uint8_t> bytes;
  bytes.reserve(pieces.size() * kPoly4dPieceBytes);
  const auto put = [&bytes](float v) {
    const auto bits = std::bit_cast<std::uint32_t>(v);
    for (int i = 0; i < 4; ++i) bytes.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  };
  for (const Poly4dPiece& piece : pieces) {
    for (const Poly* axis : {&piece.x, &piece.y, &piece.z, &piece.yaw}) {
      for (const float c : *axis) put(c);
    }
    put(piece.duration_s);
  }
  return bytes;
}

std::vector<Poly4dPiece> DeserializePoly4d(std::span<const std::uint8_t> bytes) {
  if (bytes.size() % kPoly4dPieceBytes != 0) {
    throw MalformedPacket("poly4d data of " + std::to_string(bytes.size()) +
                          " bytes is not a multiple of " + std::to_string(kPoly4dPieceBytes));
  }
  internal::PayloadReader r(bytes, "poly4d data");
  std::vector<Poly4dPiece> pieces(bytes.size() / kPoly4dPieceBytes);
  for (Poly4dPiece& piece : pieces) {
    for (Poly* axis : {&piece.x, &piece.y, &piece.z, &piece.yaw}) {
      for (float& c : *axis) c = r.Get<float>();
    }
    piece.duration_s = r.Get<float>();
  }
  return pieces;
}

Poly4dEval EvaluatePoly4d(const Poly4dPiece& piece, float t) {
  Poly4dEval out;
  out.p_m = PolyvalXyz(piece, t);
  out.yaw_rad = Polyval(piece.yaw, t);

  Poly4dPiece deriv = piece;
  Polyder4d(deriv);
  out.v_m_s = PolyvalXyz(deriv, t);
  const float dyaw = Polyval(deriv.yaw, t);
  Polyder4d(deriv);
  out.a_m_s2 = PolyvalXyz(deriv, t);
  Polyder4d(deriv);
  out.jerk_m_s3 = PolyvalXyz(deriv, t);

  const Vec thrust = {out.a_m_s2[0] + 0.0f, out.a_m_s2[1] + 0.0f, out.a_m_s2[2] + kGravity_m_s2};
  const Vec z_body = Normalize(thrust);
  const Vec x_world = {std::cos(out.yaw_rad), std::sin(out.yaw_rad), 0.0f};
  const Vec y_body = Normalize(Cross(z_body, x_world));
  const Vec x_body = Cross(y_body, z_body);
  const Vec h_w = Scale(1.0f / Mag(thrust), OrthUnit(out.jerk_m_s3, z_body));
  out.omega_rad_s = {-Dot(h_w, y_body), Dot(h_w, x_body), z_body[2] * dyaw};
  return out;
}

Poly4dEval EvaluatePiecewise(std::span<const Poly4dPiece> pieces, float t_s) {
  if (pieces.empty()) throw std::invalid_argument("EvaluatePiecewise: no pieces");
  const auto [k, t_local] = LocatePiece(pieces, t_s);
  if (k < pieces.size()) return EvaluatePoly4d(pieces[k], t_local);
  Poly4dEval end = EvaluatePoly4d(pieces.back(), pieces.back().duration_s);
  end.v_m_s = end.a_m_s2 = end.jerk_m_s3 = end.omega_rad_s = Vec{};
  return end;
}

Poly4dFit FitPoly4d(std::span<const double> t_s, std::span<const std::array<double, 3>> p_m,
                    double max_error_m, std::size_t max_pieces) {
  CheckFitInput(t_s, p_m, max_error_m, max_pieces);
  std::vector<double> breaks = {t_s.front(), t_s.back()};
  std::vector<double> piece_error;
  while (true) {
    Poly4dFit fit;
    fit.pieces = SolvePieces(breaks, t_s, p_m);
    fit.max_error_m = MeasureError(fit.pieces, breaks, t_s, p_m, &piece_error);
    if (fit.max_error_m <= max_error_m) return fit;
    if (fit.pieces.size() >= max_pieces) {
      std::ostringstream msg;
      msg << "FitPoly4d: " << max_pieces << " poly4d pieces (" << max_pieces * kPoly4dPieceBytes
          << " of " << kTrajectoryMemoryBytes << " trajectory-memory bytes) reach a max error of "
          << fit.max_error_m << " m, above the bound of " << max_error_m
          << " m; sample more coarsely, relax the bound or split the trajectory";
      throw TrajectoryCapacityError(msg.str());
    }
    const auto worst = static_cast<std::size_t>(
        std::max_element(piece_error.begin(), piece_error.end()) - piece_error.begin());
    breaks.insert(breaks.begin() + static_cast<std::ptrdiff_t>(worst) + 1,
                  0.5 * (breaks[worst] + breaks[worst + 1]));
  }
}

}  // namespace skein::crtp
