#pragma once
/// @file
/// A sound enclosure of lambda_top = lambda_max(I + L) of the base graph in O(N · degree) time and
/// memory, for the start-up gain check at large N: degree and Collatz–Wielandt bounds above, the
/// Rayleigh quotient of a Lanczos Ritz vector below.

#include <string>
#include <vector>

#include "skein/core/topology.h"

namespace skein::core {

/// lower <= lambda_max(I + L) <= upper, both rigorous up to a stated rounding margin.
struct LambdaTopEnclosure {
  double lower = 1.0;  ///< max(d_max + 2, Rayleigh quotient of the Ritz vector) (1 without edges)
  double upper = 1.0;  ///< min(1 + Anderson–Morley, Collatz–Wielandt ratio of I + Q)
  /// The Lanczos estimate: the Rayleigh quotient theta of the Ritz vector y and its residual
  /// r = ||(I + L) y - theta y|| / ||y||; some eigenvalue of I + L lies in [theta - r, theta + r].
  double ritz = 1.0;
  double residual = 0.0;
  int lanczos_steps = 0;
  int power_iterations = 0;
  std::string upper_method;  ///< "anderson_morley" or "collatz_wielandt" (the tighter one)
};

struct EnclosureOptions {
  /// Krylov dimension cap (two passes, three vectors each); 0: no Lanczos, lower = d_max + 2.
  int max_lanczos_steps = 200;
  double lanczos_tolerance = 1e-7;  ///< stop when the top Ritz value moves less than this (rel.)
  int max_power_iterations = 60;    ///< Collatz–Wielandt iterations on I + Q
};

/// Anderson–Morley: lambda_max(L) <= max over edges {i, j} of d_i + d_j (0 without edges).
double CalcAndersonMorleyBound(const Topology& topology);

/// y = (I + L) x for the base graph, from the adjacency lists (no N x N matrix).
void ApplyShiftedLaplacian(const Topology& topology, const std::vector<double>& x,
                           std::vector<double>* y);

/// Encloses lambda_top of the base graph. Removing links never raises lambda_max(L) (L_base =
/// L_sub + sum of edge Laplacians, each positive semidefinite; Weyl), so `upper` bounds every
/// subgraph the link model can produce. Upper bounds: Anderson–Morley, and the Collatz–Wielandt
/// ratio max_i ((I + Q) x)_i / x_i of the signless Laplacian Q = D + W for positive x from a power
/// iteration started at the degrees (its first ratio is Lemma 1's d_i + m_i); lambda_max(L) <=
/// lambda_max(Q), with equality on bipartite graphs. Lower bounds: Grone–Merris lambda_max(L) >=
/// d_max + 1, and the Rayleigh quotient y^T (I + L) y / y^T y of the top Ritz vector of a
/// Lanczos run from a fixed pseudo-random start. Each bound is widened by its worst-case rounding.
LambdaTopEnclosure EncloseLambdaTop(const Topology& topology, const EnclosureOptions& options = {});

}  // namespace skein::core
