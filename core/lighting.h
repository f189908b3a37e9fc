// SPEC.md "Lighting", written once: the per-vertex illumination in setup and
// the per-pixel one in the lit span kernels call the same function, so the
// two modes round alike.
#pragma once

#include <cmath>
#include <limits>
#include <numbers>

#include "core/scene.h"

namespace raster {

// A light (almost) on the surface: D / P is capped at kMaxLightScale, its
// value for a light sqrt(kMinLightDistance2) = 1e-10 scene units straight
// ahead. The bound is applied to the result, where it also catches
// what the scaled form below can underflow to (x / 0 = inf when a far
// pixel's zinv^3 or a tiny r^3 underflows); at r = 0 exactly n . d = 0 and
// 0 / 0 = NaN, which the clamp maps to D = 0.
inline constexpr float kMinLightDistance2 = 1e-20f;
inline constexpr float kMaxLightScale = 1.0f / (4.0f * std::numbers::pi_v<float> * kMinLightDistance2);
// A zero normal (a smooth normal interpolated through zero, or a degenerate
// one) has no direction: |n|^2 counts as at least this, so a normal shorter
// than 1e-15 leaves the pixel lit by N alone (n . d is as small as n is).
inline constexpr float kMinNormalLength2 = 1e-30f;
inline constexpr float kFourPi = 4.0f * std::numbers::pi_v<float>;

// D / P = max(n . l, 0) / (4 pi r^2) at a point p, from its position times s
// (`ps` = p s, s > 0: the kernels' zinv-weighted position, s = zinv; s = 1
// for a plain position) and a normal m of any length (|m|^2 = len2; 1 for a
// normal known to be unit). With d = L - p, d' = s d = s L - ps:
//   n . l / r^2 = (m . d') s^2 / (|m| |d'| |d'|^2)
// so D / P = (m . d') s^2 / (sqrt(len2 |d'|^2) |d'|^2 4 pi): one square root,
// one division, and no 1 / s. Written on scalars so that the lit kernels'
// 8-lane loops vectorise it. Conditioning: with the light near the camera
// (automatic framing puts it there) |d'| = zinv |d| is O(1) whatever the
// scene's scale; s^2 must stay a normal float (depth below 1e19; framing's
// kMaxSceneRadius keeps scenes far inside).
[[gnu::always_inline]] inline float light_scale(glm::vec3 light_pos, float s, float psx, float psy, float psz,
                                                float mx, float my, float mz, float len2) {
    const float ss = s * s;
    const float dx = light_pos.x * s - psx, dy = light_pos.y * s - psy, dz = light_pos.z * s - psz;
    const float r2 = dx * dx + dy * dy + dz * dz;  // = s^2 r^2
    len2 = len2 > kMinNormalLength2 ? len2 : kMinNormalLength2;
    float scale = ((mx * dx + my * dy + mz * dz) * ss) / (std::sqrt(len2 * r2) * (r2 * kFourPi));
    scale = scale > 0.0f ? scale : 0.0f;  // also NaN (r = 0) -> 0
    return scale < kMaxLightScale ? scale : kMaxLightScale;
}

// rho * (D + N) per channel, given D / P.
[[gnu::always_inline]] inline float lit(float rho, float power, float indirect, float scale) {
    return rho * (power * scale + indirect);
}

// The lab's illumination D + N at a surface point p with unit normal n
// (SPEC.md), without rho. Weighted by s = 1 / r, so that |d'| = 1 at any
// scale (with s = 1, r^3 overflows float beyond r ~ 7e12, inside the scene
// sizes framing accepts); r = 0 or an overflowing r^2 keep s = 1 (the clamp
// in light_scale then decides).
inline glm::vec3 illumination(glm::vec3 p, glm::vec3 n, const Light& light) {
    const glm::vec3 d = light.position - p;
    const float r2 = glm::dot(d, d);
    const float s = r2 > 0.0f && r2 < std::numeric_limits<float>::infinity() ? 1.0f / std::sqrt(r2) : 1.0f;
    const glm::vec3 ps = p * s;
    float scale = light_scale(light.position, s, ps.x, ps.y, ps.z, n.x, n.y, n.z, 1.0f);
    return light.power * scale + light.indirect;
}

}  // namespace raster
