// Spatial-vector transforms, including the paper's "virtual sensor" (Sec. II-C, Fig. 6): a wrench
// measured at the wrist sensor S re-expressed at an oriented keypoint K.
#pragma once

#include "common/notation.h"

namespace kpam2 {

// The wrench F_S_S ([τ; f] applied at S's origin, expressed in S) shifted to K's origin and
// expressed in K, given X_SK (pose of K in S): f_K = R_KS f_S, τ_K = R_KS (τ_S + p_KS × f_S).
Vector6 ShiftWrenchToFrame(const Isometry3& X_SK, const Vector6& F_S_S);

// Re-expresses a spatial vector ([angular; linear]) from frame B to frame A: R_AB applied to both.
Vector6 ReExpress(const Matrix3& R_AB, const Vector6& s_B);

// Spatial velocity of frame K (rigid with frame G) from that of G, both measured in W and
// expressed in W: ω unchanged, v_K = v_G + ω × p_GK_W.
Vector6 ShiftVelocity(const Vector6& V_WG_W, const Vector3& p_GK_W);

// The 3-vector of a small rotation: the axis-angle vector of R (rad).
Vector3 RotationToAxisAngle(const Matrix3& R);

}  // namespace kpam2
