// Built-in scenes: the lab's Cornell box and procedural stress scenes.
#pragma once

#include <cstdint>

#include "core/scene.h"

namespace raster {

// SPEC.md's lab model: 30 triangles, the lab's colours and face normals,
// scaled to [-1, 1]^3 with x right, y down, z forward.
Scene cornell_box();

// n x n UV spheres (16 rings x 32 segments, 960 triangles each, smooth
// normals) in a grid in the plane z = 0 that fills the default camera's view.
Scene sphere_grid(int n);

// A textured floor seen at a grazing angle from the default camera (a
// 512x512 checker with its mip chain): the minified-texture benchmark view.
Scene textured_plane();

// A seeded scene of awkward triangles for property tests: tiny, huge,
// degenerate, off-screen, crossing the near plane, overlapping at equal
// depth, with face or smooth normals, constant or varying colours and, when
// `textured`, a procedural texture.
struct RandomSceneOptions {
    int triangles = 40;
    bool textured = true;
};
Scene random_scene(uint64_t seed, const RandomSceneOptions& options = {});

}  // namespace raster
