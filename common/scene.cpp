#include "common/scene.h"

#include "common/error.h"

#include <algorithm>
#include <cmath>

namespace keylight {

namespace {

// Materials, in normalized scalar units; the "scene" transfer-function preset colours them.
constexpr float kSoft = 0.35f;
constexpr float kMedium = 0.6f;
constexpr float kHard = 0.85f;

float sphere(glm::vec3 p, glm::vec3 c, float r) {
    return glm::length(p - c) - r;
}

float box(glm::vec3 p, glm::vec3 c, glm::vec3 half) {
    const glm::vec3 q = glm::abs(p - c) - half;
    return glm::length(glm::max(q, glm::vec3(0.0f))) +
           std::min(std::max(q.x, std::max(q.y, q.z)), 0.0f);
}

// Torus around the y axis through c: the hole shows from the front.
float torusY(glm::vec3 p, glm::vec3 c, float major, float minor) {
    const glm::vec3 q = p - c;
    const float ring = std::sqrt(q.x * q.x + q.z * q.z) - major;
    return std::sqrt(ring * ring + q.y * q.y) - minor;
}

} // namespace

Volume makeBuiltinScene(int n) {
    if (n < 8)
        throw InputError("--scene-size must be at least 8, got " + std::to_string(n));
    const float voxel = 2.0f / float(n);
    const float edge = 1.5f * voxel; // width of the smooth material boundary
    auto cover = [&](float d) { return std::clamp(0.5f - d / edge, 0.0f, 1.0f); };

    // Stones in the bowl: fixed positions so the scene is the same everywhere.
    const glm::vec3 bowl(-0.42f, 0.0f, -0.3f);
    std::vector<glm::vec4> stones;
    for (int i = 0; i < 14; ++i) {
        const float a = 2.39996f * float(i); // golden angle spiral
        const float r = 0.26f * std::sqrt((float(i) + 0.5f) / 14.0f);
        const float z = -0.16f - 0.05f * float(i % 3);
        stones.push_back({bowl.x + r * std::cos(a), bowl.y + r * std::sin(a), bowl.z + z,
                          0.055f + 0.02f * float(i % 4) / 3.0f});
    }

    std::vector<float> f(std::size_t(n) * n * n);
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const glm::vec3 p = (glm::vec3(x, y, z) + 0.5f) * voxel - 1.0f;
                float v = 0.0f;
                // Base plate with a grid of fine grooves.
                {
                    float d = box(p, {0.0f, 0.0f, -0.82f}, {0.85f, 0.85f, 0.06f});
                    const float gx = std::fabs(std::fmod(p.x + 2.0f, 0.16f) - 0.08f);
                    const float gy = std::fabs(std::fmod(p.y + 2.0f, 0.16f) - 0.08f);
                    const float groove = std::min(gx, gy) - 0.018f;
                    d = std::max(d, -std::max(groove, -(p.z + 0.79f)));
                    v = std::max(v, kMedium * cover(d));
                }
                // Bowl: lower half of a spherical shell, open at the top (a concavity).
                {
                    float d = std::fabs(sphere(p, bowl, 0.36f)) - 0.035f;
                    d = std::max(d, p.z - bowl.z);
                    v = std::max(v, kHard * cover(d));
                }
                for (const auto& s : stones)
                    v = std::max(v, kMedium * cover(sphere(p, glm::vec3(s), s.w)));
                // Torus: a hole through which the key light passes.
                v = std::max(v, kHard * cover(torusY(p, {0.45f, 0.15f, -0.25f}, 0.27f, 0.085f)));
                // Block with drilled holes on its faces (concavities and rims).
                {
                    float d = box(p, {0.4f, -0.5f, -0.55f}, {0.2f, 0.2f, 0.2f});
                    for (int i = 0; i < 3; ++i)
                        for (int j = 0; j < 3; ++j) {
                            const glm::vec3 h(0.4f + 0.12f * float(i - 1), -0.5f,
                                              -0.55f + 0.12f * float(j - 1));
                            const float hole =
                                std::sqrt((p.x - h.x) * (p.x - h.x) + (p.z - h.z) * (p.z - h.z)) -
                                0.035f;
                            d = std::max(d, -hole);
                        }
                    v = std::max(v, kHard * cover(d));
                }
                // Soft rippled blob with dimples on top: translucent material over the rest.
                {
                    const glm::vec3 c(0.05f, 0.1f, 0.38f);
                    const glm::vec3 q = p - c;
                    const float ripple = 0.012f * std::sin(40.0f * q.x) * std::sin(40.0f * q.y) *
                                         std::sin(40.0f * q.z);
                    float d = sphere(p, c, 0.34f) + ripple;
                    for (int i = 0; i < 6; ++i) {
                        const float a = 1.0472f * float(i);
                        const glm::vec3 dimple =
                            c + 0.34f * glm::normalize(glm::vec3(std::cos(a), std::sin(a), 0.55f));
                        d = std::max(d, -sphere(p, dimple, 0.09f));
                    }
                    const float shell = std::max(d, -(d + 0.06f)); // hollow: a 0.06 thick skin
                    v = std::max(v, kSoft * cover(shell));
                    v = std::max(v, kHard * cover(sphere(p, c, 0.12f))); // a hard core inside
                }
                f[(std::size_t(z) * n + y) * n + x] = v;
            }
    return makeVolume({n, n, n}, {1.0, 1.0, 1.0}, std::move(f), "built-in scene");
}

} // namespace keylight
