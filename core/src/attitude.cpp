#include "astrodeck/core/attitude.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <string>

#include "validation.hpp"

namespace astrodeck {
namespace {

using detail::CheckClosed;
using detail::CheckOpenClosed;

using Indices = std::vector<int>;

constexpr double kEpsilon = std::numeric_limits<double>::epsilon();

// Below this estimated |q_w| of the ref-from-sensor quaternion (rotation angle above 120 deg)
// QUEST evaluates the three 180-degree-rotated reference frames and keeps the best
// conditioned one. One of them always has |q_w'| >= sqrt((1 - 0.25) / 3) = 0.5.
constexpr double kSequentialRotationThreshold = 0.5;

[[maybe_unused]] bool IsUnit(const Vec3& v) { return v.allFinite() && std::abs(v.norm() - 1.0) < 1e-6; }

[[maybe_unused]] bool IsValidStar(const AttitudeStar& star) {
  const bool isotropic_ok = IsUnit(star.w_sensor) && IsUnit(star.v_ref) && std::isfinite(star.sigma_rad) &&
                            star.sigma_rad > 0.0;
  if (!isotropic_ok || !star.anisotropic()) return isotropic_ok;
  return IsUnit(star.along_sensor) && std::abs(star.along_sensor.dot(star.w_sensor)) < 1e-6 &&
         std::isfinite(star.sigma_along_rad) && star.sigma_along_rad >= star.sigma_rad;
}

// The Wahba weight: 1 / sigma^2, or for an anisotropic star the geometric mean of its two
// weights (only the starting point of the refinement depends on it).
double Weight(const AttitudeStar& star) {
  return star.anisotropic() ? 1.0 / (star.sigma_rad * star.sigma_along_rad) : 1.0 / (star.sigma_rad * star.sigma_rad);
}

// The tangent-plane weight W (1/rad^2) of ANISOTROPIC STARS (attitude.hpp), in w's axes.
Mat3 TangentWeight(const AttitudeStar& star) {
  const Vec3& w = star.w_sensor;
  const double across = 1.0 / (star.sigma_rad * star.sigma_rad);
  Mat3 W = across * (Mat3::Identity() - w * w.transpose());
  if (star.anisotropic()) {
    const double along = 1.0 / (star.sigma_along_rad * star.sigma_along_rad);
    W.noalias() += (along - across) * star.along_sensor * star.along_sensor.transpose();
  }
  return W;
}

// A star's residual against R_sensor_from_ref, normalised by its sigmas, and its share of
// the loss (1/2 r^T W r). Isotropic: angle / sigma and 1/2 a |r|^2 as in Wahba's loss.
struct NormalizedResidual {
  double angle_rad = 0.0;
  double normalized = 0.0;
  double loss = 0.0;
};

NormalizedResidual Normalize(const AttitudeStar& star, const Mat3& R_sensor_from_ref) {
  NormalizedResidual out;
  const Vec3 predicted = R_sensor_from_ref * star.v_ref;
  const Vec3 r = star.w_sensor - predicted;
  out.angle_rad = AngleBetween(star.w_sensor, predicted);
  if (star.anisotropic()) {
    const double r_W_r = r.dot(TangentWeight(star) * r);
    out.normalized = std::sqrt(r_W_r);
    out.loss = 0.5 * r_W_r;
  } else {
    out.normalized = out.angle_rad / star.sigma_rad;
    out.loss = 0.5 * Weight(star) * r.squaredNorm();
  }
  return out;
}

// Attitude profile matrix B = sum_i a_i w_i v_i^T with the weights normalised to sum 1.
// R_sensor_from_ref maximises the gain tr(R B^T) = sum_i a_i w_i . (R v_i).
Mat3 ProfileMatrix(const std::vector<AttitudeStar>& stars, const Indices& used) {
  double weight_sum = 0.0;
  for (int i : used) weight_sum += Weight(stars[i]);
  Mat3 B = Mat3::Zero();
  for (int i : used) {
    B.noalias() += (Weight(stars[i]) / weight_sum) * stars[i].w_sensor * stars[i].v_ref.transpose();
  }
  return B;
}

// z = sum_i a_i w_i x v_i, from the antisymmetric part of B.
Vec3 ZVector(const Mat3& B) {
  return Vec3(B(1, 2) - B(2, 1), B(2, 0) - B(0, 2), B(0, 1) - B(1, 0));
}

// Davenport's K matrix for the Hamilton quaternion q_ref_from_sensor = (w, x, y, z):
//
//   K = [ sigma   z^T           ]      sigma = tr B, S = B + B^T, z as above,
//       [ z       S - sigma I   ]
//
// with q^T K q = tr(R_sensor_from_ref B^T) for R_ref_from_sensor = R(q). Derivation: with
// R(q) = (w^2 - |v|^2) I + 2 v v^T + 2 w [v]x (Hamilton), tr(R(q) B) = (w^2 - |v|^2) tr B
// + 2 v^T B v + 2 w v . z', where z' = (B32 - B23, B13 - B31, B21 - B12) (1-based); applied
// to R_ref_from_sensor and B^T this is the K above. (Shuster writes the same matrix for his
// JPL quaternion of A = R_sensor_from_ref, (q1, q2, q3, q4) = our (x, y, z, w).)
Eigen::Matrix4d KMatrix(const Mat3& B) {
  const double sigma = B.trace();
  const Mat3 S = B + B.transpose();
  const Vec3 z = ZVector(B);
  Eigen::Matrix4d K;
  K(0, 0) = sigma;
  K.block<3, 1>(1, 0) = z;
  K.block<1, 3>(0, 1) = z.transpose();
  K.block<3, 3>(1, 1) = S - sigma * Mat3::Identity();
  return K;
}

Quat QuatFromWxyz(double w, const Vec3& xyz) { return Quat(w, xyz.x(), xyz.y(), xyz.z()); }

Quat CanonicalSign(Quat q) {
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  return q;
}

// QUEST's unnormalised eigenvector for the profile matrix B at the eigenvalue lambda:
// with M = (lambda + sigma) I - S, K q = lambda q gives M v = w z, so
// (w, v) is proportional to (gamma, X) = (det M, adj(M) z). adj(M) is formed from cross
// products of M's columns (exact for 3x3, no division). By the identity
// adj(lambda I - K) = p'(lambda) q q^T, (gamma, X) = p'(lambda) q_w q: its norm measures
// how well this reference frame conditions the solution.
struct GibbsCandidate {
  double gamma = 0.0;
  Vec3 X = Vec3::Zero();
  double norm() const { return std::sqrt(gamma * gamma + X.squaredNorm()); }
};

GibbsCandidate QuestCandidate(const Mat3& B, double lambda) {
  const double sigma = B.trace();
  const Mat3 M = (lambda + sigma) * Mat3::Identity() - (B + B.transpose());
  const Vec3 c0 = M.col(0), c1 = M.col(1), c2 = M.col(2);
  const Vec3 adj_row0 = c1.cross(c2), adj_row1 = c2.cross(c0), adj_row2 = c0.cross(c1);
  const Vec3 z = ZVector(B);
  GibbsCandidate out;
  out.gamma = c0.dot(adj_row0);
  out.X = Vec3(adj_row0.dot(z), adj_row1.dot(z), adj_row2.dot(z));
  return out;
}

WahbaSolution SolveQuest(const Mat3& B, int max_newton_iterations) {
  WahbaSolution out;
  // Characteristic equation of K (Shuster & Oh 1981):
  //   p(l) = (l^2 - a)(l^2 - b) - c l + c sigma - d
  //   a = sigma^2 - kappa, b = sigma^2 + z^T z, c = Delta + z^T S z, d = z^T S^2 z,
  //   kappa = tr adj(S), Delta = det S.
  const double sigma = B.trace();
  const Mat3 S = B + B.transpose();
  const Vec3 z = ZVector(B);
  const double kappa = S(1, 1) * S(2, 2) - S(1, 2) * S(2, 1) + S(0, 0) * S(2, 2) - S(0, 2) * S(2, 0) +
                       S(0, 0) * S(1, 1) - S(0, 1) * S(1, 0);
  const double delta = S.determinant();
  const Vec3 Sz = S * z;
  const double a = sigma * sigma - kappa;
  const double b = sigma * sigma + z.squaredNorm();
  const double c = delta + z.dot(Sz);
  const double d = Sz.squaredNorm();
  const double constant = a * b + c * sigma - d;
  const auto p = [&](double l) { return ((l * l - (a + b)) * l - c) * l + constant; };
  const auto dp = [&](double l) { return (4.0 * l * l - 2.0 * (a + b)) * l - c; };

  // Newton from the sum of the normalised weights, 1 >= lambda_max. Every root of p is real
  // (K is symmetric) and <= 1, so from the right of the largest root the iteration
  // decreases monotonically onto it. Converged when the step is below 1e-13 or below the
  // rounding level of p (~64 eps) divided by the slope.
  double lambda = 1.0;
  double slope = 0.0;
  for (int iteration = 1; iteration <= max_newton_iterations; ++iteration) {
    slope = dp(lambda);
    if (!(slope > 0.0) || !std::isfinite(slope)) break;
    const double step = p(lambda) / slope;
    if (!std::isfinite(step)) break;
    lambda -= step;
    out.newton_iterations = iteration;
    if (std::abs(step) <= std::max(1e-13, 64.0 * kEpsilon / slope)) {
      out.converged = true;
      break;
    }
  }
  if (!out.converged) return out;
  out.lambda_max = lambda;
  slope = dp(lambda);

  GibbsCandidate best = QuestCandidate(B, lambda);
  int axis = -1;
  // Near 180 deg gamma and X both vanish: Shuster's method of sequential rotations. Rotate
  // the reference frame by 180 deg about axis k, v' = T_k v with T_k = 2 e_k e_k^T - I,
  // so B' = B T_k (lambda is unchanged: K' is orthogonally similar to K), solve for
  // q_ref'_from_sensor and undo with R_ref_from_sensor = T_k R_ref'_from_sensor.
  if (best.norm() < kSequentialRotationThreshold * std::abs(slope)) {
    for (int k = 0; k < 3; ++k) {
      Mat3 B_rotated = -B;
      B_rotated.col(k) = B.col(k);
      const GibbsCandidate candidate = QuestCandidate(B_rotated, lambda);
      if (candidate.norm() > best.norm()) {
        best = candidate;
        axis = k;
      }
    }
  }
  if (!(best.norm() > 0.0) || !std::isfinite(best.norm())) {
    out.converged = false;
    return out;
  }
  Quat q = QuatFromWxyz(best.gamma, best.X);
  q.normalize();
  if (axis >= 0) {
    const Quat q_ref_from_rotated = QuatFromWxyz(0.0, Vec3::Unit(axis));  // 180 deg about e_k
    q = q_ref_from_rotated * q;
  }
  out.sequential_rotation_axis = axis;
  out.q_ref_from_sensor = CanonicalSign(q);
  out.R_sensor_from_ref = out.q_ref_from_sensor.toRotationMatrix().transpose();
  return out;
}

WahbaSolution SolveQMethod(const Mat3& B) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> solver(KMatrix(B));
  WahbaSolution out;
  out.converged = solver.info() == Eigen::Success;
  const Eigen::Vector4d q = solver.eigenvectors().col(3);  // eigenvalues ascend
  out.lambda_max = solver.eigenvalues()(3);
  out.q_ref_from_sensor = CanonicalSign(QuatFromWxyz(q(0), q.tail<3>()));
  out.R_sensor_from_ref = out.q_ref_from_sensor.toRotationMatrix().transpose();
  return out;
}

WahbaSolution SolveSvd(const Mat3& B) {
  // Markley 1988: B = U diag(s) V^T, R_sensor_from_ref = U diag(1, 1, det U det V) V^T.
  const Eigen::JacobiSVD<Mat3> svd(B, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3& U = svd.matrixU();
  const Mat3& V = svd.matrixV();
  const double sign = U.determinant() * V.determinant() < 0.0 ? -1.0 : 1.0;
  const Vec3 s = svd.singularValues();
  WahbaSolution out;
  out.converged = true;
  out.R_sensor_from_ref = U * Vec3(1.0, 1.0, sign).asDiagonal() * V.transpose();
  out.lambda_max = s(0) + s(1) + sign * s(2);
  out.q_ref_from_sensor = CanonicalSign(Quat(Mat3(out.R_sensor_from_ref.transpose())));
  // The matrix from the quaternion is orthonormal to rounding; keep the two consistent.
  out.R_sensor_from_ref = out.q_ref_from_sensor.toRotationMatrix().transpose();
  return out;
}

WahbaSolution Solve(const std::vector<AttitudeStar>& stars, const Indices& used, WahbaMethod method,
                    int max_newton_iterations) {
  const Mat3 B = ProfileMatrix(stars, used);
  switch (method) {
    case WahbaMethod::kQuest: return SolveQuest(B, max_newton_iterations);
    case WahbaMethod::kQMethod: return SolveQMethod(B);
    case WahbaMethod::kSvd: return SolveSvd(B);
  }
  return {};
}

Mat3 InformationMatrix(const std::vector<AttitudeStar>& stars, const Indices& used) {
  Mat3 F = Mat3::Zero();
  for (int i : used) F.noalias() += StarInformation(stars[i]);
  return F;
}

// Gauss-Newton on the anisotropic loss from a Wahba solution. The predicted direction
// p = R v moves, for R' = exp(-[d]x) R, by [p]x d, so each step solves
//   (sum [p]x^T W [p]x) d = sum [p]x^T W (w - p).
// Nothing to do when every used star is isotropic (Wahba's solution is then the minimum).
void RefineAnisotropic(const std::vector<AttitudeStar>& stars, const Indices& used, WahbaSolution* solution) {
  if (!solution->converged ||
      std::none_of(used.begin(), used.end(), [&](int i) { return stars[i].anisotropic(); })) {
    return;
  }
  constexpr int kMaxSteps = 5;
  constexpr double kConvergedRad = 1e-10;  // 2e-5 arcsec
  Mat3 R = solution->R_sensor_from_ref;
  for (int step = 0; step < kMaxSteps; ++step) {
    Mat3 H = Mat3::Zero();
    Vec3 g = Vec3::Zero();
    for (int i : used) {
      const Vec3 p = R * stars[i].v_ref;
      const Mat3 J = Skew(p);
      const Mat3 W = TangentWeight(stars[i]);
      H.noalias() += J.transpose() * W * J;
      g.noalias() += J.transpose() * (W * (stars[i].w_sensor - p));
    }
    const Vec3 d = H.ldlt().solve(g);
    if (!d.allFinite()) return;  // keep the Wahba solution
    R = ExpRotation(-d) * R;
    if (d.norm() < kConvergedRad) break;
  }
  solution->q_ref_from_sensor = CanonicalSign(Quat(Mat3(R.transpose())));
  solution->R_sensor_from_ref = solution->q_ref_from_sensor.toRotationMatrix().transpose();
}


Indices AllIndices(std::size_t n) {
  Indices all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = static_cast<int>(i);
  return all;
}

}  // namespace

const char* WahbaMethodName(WahbaMethod method) {
  switch (method) {
    case WahbaMethod::kQuest: return "quest";
    case WahbaMethod::kQMethod: return "q_method";
    case WahbaMethod::kSvd: return "svd";
  }
  return "?";
}

const char* AttitudeStatusReason(AttitudeStatus status) {
  switch (status) {
    case AttitudeStatus::kOk: return "ok";
    case AttitudeStatus::kTooFewStars: return "too_few_stars";
    case AttitudeStatus::kDegenerateGeometry: return "degenerate_geometry";
    case AttitudeStatus::kNoConvergence: return "no_convergence";
    case AttitudeStatus::kHighResidual: return "high_residual";
  }
  return "?";
}

ConfigIssues AttitudeConfig::Validate() const {
  ConfigIssues issues;
  if (!(min_stars >= 2 && min_stars <= 1000)) {
    issues.push_back({"min_stars", std::to_string(min_stars), "[2, 1000]"});
  }
  CheckClosed(issues, "outlier_k_sigma", outlier_k_sigma, 1.0, 1000.0, "");
  if (!(max_newton_iterations >= 1 && max_newton_iterations <= 100)) {
    issues.push_back({"max_newton_iterations", std::to_string(max_newton_iterations), "[1, 100]"});
  }
  CheckOpenClosed(issues, "degenerate_information_ratio", degenerate_information_ratio, 0.0, 1e-2, "");
  return issues;
}

WahbaSolution SolveWahba(const std::vector<AttitudeStar>& stars, WahbaMethod method,
                         int max_newton_iterations) {
  assert(stars.size() >= 2);
  assert(std::all_of(stars.begin(), stars.end(), IsValidStar));
  return Solve(stars, AllIndices(stars.size()), method, max_newton_iterations);
}

WahbaSolution SolveWeighted(const std::vector<AttitudeStar>& stars, WahbaMethod method, int max_newton_iterations) {
  assert(stars.size() >= 2);
  assert(std::all_of(stars.begin(), stars.end(), IsValidStar));
  const Indices all = AllIndices(stars.size());
  WahbaSolution solution = Solve(stars, all, method, max_newton_iterations);
  RefineAnisotropic(stars, all, &solution);
  return solution;
}

double StarChiSquare(const AttitudeStar& star, const Mat3& R_sensor_from_ref) {
  return 2.0 * Normalize(star, R_sensor_from_ref).loss;
}

Mat3 StarInformation(const AttitudeStar& star) {
  const Vec3& w = star.w_sensor;
  const double across = 1.0 / (star.sigma_rad * star.sigma_rad);
  if (!star.anisotropic()) return across * (Mat3::Identity() - w * w.transpose());
  const Vec3& u = star.along_sensor;
  const Vec3 c = w.cross(u);
  const double along = 1.0 / (star.sigma_along_rad * star.sigma_along_rad);
  return across * u * u.transpose() + along * c * c.transpose();
}

Mat3 ShusterInformationMatrix(const std::vector<AttitudeStar>& stars) {
  assert(std::all_of(stars.begin(), stars.end(), IsValidStar));
  return InformationMatrix(stars, AllIndices(stars.size()));
}

AttitudeResult EstimateAttitude(const AttitudeInput& input, const AttitudeConfig& config) {
  assert(config.Validate().empty());
  const std::vector<AttitudeStar>& stars = input.stars;
  assert(std::all_of(stars.begin(), stars.end(), IsValidStar));

  AttitudeResult result;
  AttitudeDiagnostics& diag = result.diagnostics;
  diag.stars_input = static_cast<int>(stars.size());
  const std::size_t min_stars = static_cast<std::size_t>(std::max(config.min_stars, 2));
  if (stars.size() < min_stars) {
    result.status = AttitudeStatus::kTooFewStars;
    return result;
  }

  Indices used = AllIndices(stars.size());
  std::vector<bool> rejected(stars.size(), false);
  WahbaSolution solution;
  Eigen::SelfAdjointEigenSolver<Mat3> information;
  std::vector<StarResidual> residuals(stars.size());
  for (;;) {
    diag.stars_used = static_cast<int>(used.size());
    diag.stars_rejected = static_cast<int>(stars.size() - used.size());

    // Geometry first: collinear directions make both Wahba's problem and P singular.
    information.compute(InformationMatrix(stars, used));
    const Vec3 eigenvalues = information.eigenvalues();  // ascending
    if (!(eigenvalues(2) > 0.0) ||
        !(eigenvalues(0) >= config.degenerate_information_ratio * eigenvalues(2))) {
      result.status = AttitudeStatus::kDegenerateGeometry;
      return result;
    }

    solution = Solve(stars, used, config.method, config.max_newton_iterations);
    RefineAnisotropic(stars, used, &solution);
    ++diag.solves;
    diag.newton_iterations = solution.newton_iterations;
    diag.sequential_rotation_axis = solution.sequential_rotation_axis;
    if (!solution.converged) {
      result.status = AttitudeStatus::kNoConvergence;
      return result;
    }

    for (std::size_t i = 0; i < stars.size(); ++i) {
      const NormalizedResidual r = Normalize(stars[i], solution.R_sensor_from_ref);
      residuals[i] = {stars[i].id, r.angle_rad * kRadToArcsec, r.normalized, rejected[i]};
    }
    const auto worst = std::max_element(used.begin(), used.end(), [&](int l, int r) {
      return residuals[l].normalized < residuals[r].normalized;
    });
    if (!(residuals[*worst].normalized > config.outlier_k_sigma)) {
      result.status = AttitudeStatus::kOk;
      break;
    }
    if (!config.reject_outliers || used.size() - 1 < min_stars) {
      result.status = AttitudeStatus::kHighResidual;
      break;
    }
    rejected[*worst] = true;
    diag.rejected_ids.push_back(stars[*worst].id);
    used.erase(worst);
  }

  diag.residuals = std::move(residuals);
  double sum_squared_arcsec = 0.0;
  for (int i : used) {
    sum_squared_arcsec += diag.residuals[i].residual_arcsec * diag.residuals[i].residual_arcsec;
    diag.loss += Normalize(stars[i], solution.R_sensor_from_ref).loss;
  }
  diag.residual_rms_arcsec = std::sqrt(sum_squared_arcsec / static_cast<double>(used.size()));
  diag.lambda_max = solution.lambda_max;

  AttitudeEstimate estimate;
  estimate.R_sensor_from_ref = solution.R_sensor_from_ref;
  estimate.R_ref_from_sensor = solution.R_sensor_from_ref.transpose();
  estimate.q_ref_from_sensor = solution.q_ref_from_sensor;
  // P = F^-1 through the eigen-decomposition of the (symmetric, positive) information F.
  const Mat3& V = information.eigenvectors();
  SetCovariance(V * information.eigenvalues().cwiseInverse().asDiagonal() * V.transpose(), &estimate);
  result.estimate = estimate;
  return result;
}

void SetCovariance(const Mat3& covariance_sensor, AttitudeEstimate* estimate) {
  estimate->covariance_sensor = covariance_sensor;
  const Mat3& P = estimate->covariance_sensor;
  estimate->sigma_roll_arcsec = std::sqrt(P(0, 0)) * kRadToArcsec;
  estimate->sigma_cross_arcsec = std::sqrt(0.5 * (P(1, 1) + P(2, 2))) * kRadToArcsec;
  const double mean = 0.5 * (P(1, 1) + P(2, 2));
  const double half_difference = 0.5 * (P(1, 1) - P(2, 2));
  estimate->sigma_cross_max_arcsec = std::sqrt(mean + std::hypot(half_difference, P(1, 2))) * kRadToArcsec;
}

double ChiSquarePerDof(const AttitudeResult& result, double prior_dof) {
  const double dof = 2.0 * result.diagnostics.stars_used - 3.0;
  const double chi2 = 2.0 * result.diagnostics.loss;
  if (!(dof > 0.0) || !(prior_dof + dof > 0.0)) return 1.0;
  return (prior_dof + chi2) / (prior_dof + dof);
}

}  // namespace astrodeck
