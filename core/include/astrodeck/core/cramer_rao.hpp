// Cramer-Rao bounds of the simulated sensors: the smallest covariance any unbiased estimator
// could reach from the simulator's own noise model, used to judge how close the pipeline and
// the fusion come to it (bench/bench_fusion_mc.cpp, docs/results.md). Truth-side only: the
// bounds are computed from what the simulator rendered, never by the estimator.
//
// FRAMES: as in frames.hpp. Small errors are right-multiplied, R_true = R_est exp([d]x), so an
// error d of R_dp_from_sensor is in sensor axes and one of R_dp_from_deck in deck axes; with
// R_k = R_deck_from_sensor_k, d_deck = R_k d_sensor and an information I_sensor becomes
// R_k I_sensor R_k^T in deck axes.
//
// 1. ONE STAR'S PIXEL POSITION (render.hpp's signal chain). The star's expected electrons in
//    pixel p are mu_p(x) = F g_p(x): the Gaussian PSF integrated over the pixel and over the
//    star's tracks, all shifted by the position x (col, row), F its total signal after
//    transparency. Pixel p's variance is background + mu_p + read^2 + gain^2 / 12 (Poisson,
//    read noise, the ADC's rounding). The Fisher information of (col, row, F) is
//      J = sum_p  grad mu_p grad mu_p^T / var_p,
//    and the position's, with the flux unknown, is the Schur complement of the F entry (px^-2).
//    Saturated pixels (expected charge above full well) and pixels outside the image carry no
//    information. Left out: neighbouring stars' overlap and the background's own estimate
//    (both only raise the true bound), and the trail's shape is taken as known.
//
// 2. ONE STAR'S DIRECTION. The pixel covariance C = J_pos^-1 + A (s^2 (I - w w^T)) A^T adds the
//    seeing (s rad per axis, isotropic about the true direction w, independent per star and
//    frame) through A = d pixel / d w (the camera model, numerically). The star's information
//    about the small rotation d of R_dp_from_sensor is B^T C^-1 B with B = d pixel / d d
//    (2 x 3; the direction moves by w x d), rank 2: nothing about the rotation about w.
//
// 3. A HEAD AT ONE EPOCH. Its stars' informations add up: I_k (sensor axes). Errors common to
//    all of a head's stars (its calibration error, its motion in the mount, its time
//    alignment) are a nuisance rotation e_k with covariance C_k (sensor axes) plus D_k (deck
//    axes). Marginalising it, head k's ship attitude carries the information
//      F_k = (I_k^-1 + C_k + R_k^T D_k R_k)^-1 = (Id + I_k G_k)^-1 I_k,   G_k = C_k + R_k^T D_k R_k,
//    (the second form needs no inverse of I_k, which is near-singular about a narrow field's
//    boresight) and the fused bound over independent heads is
//      P_bound = (sum_k R_k F_k R_k^T)^-1 + C_ref     (deck axes, rad^2),
//    C_ref the dock reference's own error, common to every head. An estimator that weights the
//    heads by their stars only (fusion.hpp's joint solve) has the larger covariance of
//    fusion.hpp's COVARIANCE formula; FusedStarWeightedCovariance computes it from the same
//    inputs, so the two can be told apart.
//
// 4. A DOCK CALIBRATION. Frames i = 1..N at times t_i, each a sensor attitude with the star
//    covariance P_i = I_i^-1 (sensor axes) and the mount motion m(t_i), a first-order
//    Gauss-Markov rotation per sensor axis (sigma_a, correlation time tau, scenario.hpp).
//    The installation c is seen as y_i = c + m(t_i) + n_i; the best linear unbiased estimate
//    from all frames has the covariance
//      C_cal = (A^T S^-1 A)^-1,  A = [Id; Id; ...],  S = blockdiag(P_i) + [diag(sigma^2) exp(-|t_i - t_j| / tau)],
//    which for Gaussian noise is also its Cramer-Rao bound.
#pragma once

#include <cstddef>
#include <vector>

#include "astrodeck/core/camera.hpp"
#include "astrodeck/core/frames.hpp"
#include "astrodeck/core/render.hpp"

namespace astrodeck {

using Mat2 = Eigen::Matrix2d;

// 1. The information (px^-2, col then row) of one star's position, its tracks
// [tracks, tracks + track_count) as the renderer draws them (electrons before `transparency`).
// `imaging` must be valid; exposure_s > 0; a star with no usable pixel gives zero.
Mat2 StarPositionInformation(const StarTrack* tracks, std::size_t track_count, double transparency,
                             const ImagingConfig& imaging, double exposure_s, int width_px, int height_px);

// 2. The information (rad^-2, sensor axes) of one star about the sensor attitude, from its
// position information at `pixel` (its true mid-exposure image) and the seeing (rad, 1 sigma
// per axis). Zero when the position information is singular or the pixel does not project.
Mat3 StarAttitudeInformation(const PinholeCamera& camera, const PixelCoord& pixel,
                             const Mat2& position_information, double seeing_rad);

// 3. One head at one epoch.
struct HeadBoundInput {
  Mat3 R_deck_from_sensor = Mat3::Identity();
  Mat3 information_sensor = Mat3::Zero();        // I_k: its stars, rad^-2
  Mat3 common_covariance_sensor = Mat3::Zero();  // C_k: calibration, mount motion; rad^2
  Mat3 common_covariance_deck = Mat3::Zero();    // D_k: time alignment; rad^2
};
// P_bound in deck axes (rad^2). `heads` non-empty; the summed information must be invertible
// (at least two heads, or one head with three or more stars), else the result is not finite.
Mat3 FusedAttitudeBound(const std::vector<HeadBoundInput>& heads, const Mat3& reference_covariance_deck);
// The covariance of the star-weighted joint solve (fusion.hpp) on the same inputs, deck axes.
Mat3 FusedStarWeightedCovariance(const std::vector<HeadBoundInput>& heads, const Mat3& reference_covariance_deck);

// 4. A dock calibration's bound (sensor axes, rad^2). `times_s` and `informations_sensor`
// (each invertible) have the same length >= 1; mount_sigma_rad per sensor axis (roll about X,
// cross Y, cross Z) >= 0; correlation_time_s > 0.
Mat3 CalibrationBound(const std::vector<double>& times_s, const std::vector<Mat3>& informations_sensor,
                      const Vec3& mount_sigma_rad, double correlation_time_s);

}  // namespace astrodeck
