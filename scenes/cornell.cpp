#include <vector>

#include "scenes/builtin.h"

namespace raster {

namespace {
using Soup = std::vector<Triangle>;

void add(Soup& s, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 color) {
    Triangle t;
    t.pos = {a, b, c};
    t.rho = {color, color, color};
    s.push_back(t);
}

// A box of the lab's model: bottom corners a..d, top corners e..h.
void add_block(Soup& s, const glm::vec3 (&v)[8], glm::vec3 color) {
    const auto &A = v[0], &B = v[1], &C = v[2], &D = v[3], &E = v[4], &F = v[5], &G = v[6],
               &H = v[7];
    add(s, E, B, A, color), add(s, E, F, B, color);  // front
    add(s, F, D, B, color), add(s, F, H, D, color);  // front (right)
    add(s, H, C, D, color), add(s, H, G, C, color);  // back
    add(s, G, E, C, color), add(s, E, A, C, color);  // left
    add(s, G, F, E, color), add(s, G, H, F, color);  // top
}
}  // namespace

Scene cornell_box() {
    const glm::vec3 red(0.75f, 0.15f, 0.15f), yellow(0.75f, 0.75f, 0.15f),
        green(0.15f, 0.75f, 0.15f), cyan(0.15f, 0.75f, 0.75f), blue(0.15f, 0.15f, 0.75f),
        purple(0.75f, 0.15f, 0.75f), white(0.75f, 0.75f, 0.75f);
    Soup s;
    const float L = 555.0f;  // side of the box in the lab's units
    {
        glm::vec3 A(L, 0, 0), B(0, 0, 0), C(L, 0, L), D(0, 0, L);
        glm::vec3 E(L, L, 0), F(0, L, 0), G(L, L, L), H(0, L, L);
        add(s, C, B, A, green), add(s, C, D, B, green);     // floor
        add(s, A, E, C, purple), add(s, C, E, G, purple);   // left wall
        add(s, F, B, D, yellow), add(s, H, F, D, yellow);   // right wall
        add(s, E, F, G, cyan), add(s, F, H, G, cyan);       // ceiling
        add(s, G, D, C, white), add(s, G, H, D, white);     // back wall
    }
    const glm::vec3 short_block[8] = {{290, 0, 114}, {130, 0, 65},  {240, 0, 272},  {82, 0, 225},
                                      {290, 165, 114}, {130, 165, 65}, {240, 165, 272}, {82, 165, 225}};
    add_block(s, short_block, red);
    const glm::vec3 tall_block[8] = {{423, 0, 247}, {265, 0, 296}, {472, 0, 406}, {314, 0, 456},
                                     {423, 330, 247}, {265, 330, 296}, {472, 330, 406}, {314, 330, 456}};
    add_block(s, tall_block, blue);
    // The lab's scaling to [-1, 1], flipping x and y.
    for (Triangle& t : s) {
        for (glm::vec3& v : t.pos) {
            v *= 2.0f / L;
            v -= glm::vec3(1.0f);
            v.x *= -1.0f;
            v.y *= -1.0f;
        }
        glm::vec3 n = lab_face_normal(t.pos[0], t.pos[1], t.pos[2]);
        t.normal = {n, n, n};
    }
    // One mesh (one material), no vertex shared: each triangle's face normal
    // is its own, and two triangles of a face may differ in the last bits.
    Scene scene;
    scene.name = "cornell";
    for (const Triangle& t : s) scene.add(t);
    return scene;
}

}  // namespace raster
