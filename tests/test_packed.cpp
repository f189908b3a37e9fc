// The tiler's packed screen triangles: a round trip gives back, bit for bit,
// every field the triangle's recipe reads (core/raster.cpp), for random
// triangles of every recipe, and each takes the words its recipe needs.
#include <bit>
#include <cstddef>
#include <cstring>
#include <random>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "tiler/packed_triangle.h"

namespace raster {
namespace {

uint32_t bits(float f) { return std::bit_cast<uint32_t>(f); }

// The per-triangle fields the span kernels read for the recipe `f`, written
// out from core/raster.cpp's shaders (not from the packer's table).
std::vector<uint32_t> recipe_fields(const ScreenTriangle& t) {
    const unsigned f = t.flags;
    std::vector<uint32_t> out;
    auto put = [&](float v) { out.push_back(bits(v)); };
    if (!(f & kVaryColor)) put(t.rho.x), put(t.rho.y), put(t.rho.z);            // ColorShader, LitShader
    if ((f & kLit) && !(f & kSmoothNormal)) put(t.normal.x), put(t.normal.y), put(t.normal.z);  // LitShader
    if (f & kTextured) {                                                            // base_texture_block
        out.push_back(static_cast<uint32_t>(t.texture));
        put(t.du_dx), put(t.du_dy), put(t.dv_dx), put(t.dv_dy), put(t.alpha_cutoff), put(t.alpha);
    }
    if (f & (kTextured | kEmissiveTextured)) put(t.dz_dx), put(t.dz_dy);
    if (f & kVaryAlpha) put(t.alpha), put(t.mask_cutoff), out.push_back(t.alpha_attr);  // mask_by_vertex_alpha
    if (f & kEmissive) put(t.emissive.x), put(t.emissive.y), put(t.emissive.z);          // add_emission
    if (f & kEmissiveTextured) {
        out.push_back(static_cast<uint32_t>(t.emissive_texture)), out.push_back(t.emissive_uv_attr);
        put(t.deu_dx), put(t.deu_dy), put(t.dev_dx), put(t.dev_dy);
    }
    return out;
}

// Slots of ScreenVertex::a the kernels' loops read for a triangle using
// `used` of them: core/raster.cpp's with_attrib_count rounds used_attribs up
// to 4, 8, kBaseAttribs or kMaxAttribs, and every reader of the slots
// (Edge::init_attribs / attribs_at, then the spans and packed lanes made
// from them) loops k < that count; no reader reads past it, so the slots
// past it are not checked. Those in [used, count) must come back 0.
int read_slots(int used) {
    if (used <= 4) return 4;
    if (used <= 8) return 8;
    return used <= kBaseAttribs ? kBaseAttribs : kMaxAttribs;
}

struct Recipe {
    unsigned flags;
    bool own_emissive_uv;  // with kEmissiveTextured: its own uv, not the base colour's
};

// A random triangle of the recipe, laid out as setup's `assemble` does:
// arbitrary bit patterns in every slot and field it uses, 0 in the slots it
// does not, and garbage in the fields it does not. Returns the slots used.
int random_triangle(std::mt19937& rng, Recipe r, ScreenTriangle& t) {
    auto any = [&] { return std::bit_cast<float>(static_cast<uint32_t>(rng())); };
    std::memset(&t, 0xA5, sizeof t);  // unused fields: whatever
    t.flags = static_cast<uint8_t>(r.flags);
    const VaryingLayout layout = varying_layout(r.flags);
    int tail = layout.tail;
    t.uv_attr = (r.flags & kTextured) ? static_cast<uint8_t>(layout.uv) : 0;
    t.emissive_uv_attr = 0, t.alpha_attr = 0;
    if (r.flags & kEmissiveTextured) {
        if (r.own_emissive_uv) t.emissive_uv_attr = static_cast<uint8_t>(tail), tail += kUvSize;
        else t.emissive_uv_attr = t.uv_attr;
    }
    if (r.flags & kVaryAlpha) t.alpha_attr = static_cast<uint8_t>(tail), tail += kAlphaSize;
    t.wide = tail > kBaseAttribs;
    t.short_edges_left = rng() & 1;
    t.x0 = static_cast<int32_t>(rng() % 20000), t.y0 = static_cast<int32_t>(rng() % 20000);
    t.x1 = t.x0 + static_cast<int32_t>(rng() % 300), t.y1 = t.y0 + static_cast<int32_t>(rng() % 300);
    for (ScreenVertex& v : t.v) {
        v.x = any(), v.y = any();
        for (int k = 0; k < read_slots(tail); ++k) v.a[k] = k < tail ? any() : 0.0f;
    }
    t.rho = {any(), any(), any()}, t.normal = {any(), any(), any()}, t.emissive = {any(), any(), any()};
    t.texture = static_cast<int32_t>(rng()), t.emissive_texture = static_cast<int32_t>(rng());
    t.du_dx = any(), t.du_dy = any(), t.dv_dx = any(), t.dv_dy = any(), t.dz_dx = any(), t.dz_dy = any();
    t.deu_dx = any(), t.deu_dy = any(), t.dev_dx = any(), t.dev_dy = any();
    t.alpha = any(), t.alpha_cutoff = any(), t.mask_cutoff = any();
    return tail;
}

// Every recipe setup can make: kSmoothNormal only with kLit, the emissive
// texture only with emission, its uv shared only when there is a base uv.
std::vector<Recipe> all_recipes() {
    std::vector<Recipe> out;
    for (unsigned f = 0; f < 128; ++f) {
        if ((f & kSmoothNormal) && !(f & kLit)) continue;
        if ((f & kEmissiveTextured) && !(f & kEmissive)) continue;
        out.push_back({f, true});
        if ((f & kEmissiveTextured) && (f & kTextured)) out.push_back({f, false});
    }
    return out;
}

::testing::AssertionResult same_drawn_fields(const ScreenTriangle& a, const ScreenTriangle& b, int used) {
    auto fail = [&](const char* what) {
        return ::testing::AssertionFailure() << what << " differs, flags " << int(a.flags);
    };
    if (a.x0 != b.x0 || a.y0 != b.y0 || a.x1 != b.x1 || a.y1 != b.y1) return fail("bounds");
    if (a.flags != b.flags || a.wide != b.wide || a.short_edges_left != b.short_edges_left) return fail("flags");
    if ((a.flags & kTextured) && a.uv_attr != b.uv_attr) return fail("uv_attr");
    for (int i = 0; i < 3; ++i) {
        if (bits(a.v[i].x) != bits(b.v[i].x) || bits(a.v[i].y) != bits(b.v[i].y)) return fail("x, y");
        for (int k = 0; k < read_slots(used); ++k)
            if (bits(a.v[i].a[k]) != bits(b.v[i].a[k]))
                return ::testing::AssertionFailure() << "vertex " << i << " slot " << k << " differs, flags "
                                                     << int(a.flags);
    }
    if (recipe_fields(a) != recipe_fields(b)) return fail("a per-triangle field");
    return ::testing::AssertionSuccess();
}

// Words a recipe takes, counted from the fields the kernels read: a 5-word
// header (bounds, the one-byte fields), x, y and the used slots per vertex.
size_t expected_words(const ScreenTriangle& t, int slots) {
    size_t fields = recipe_fields(t).size();
    if (t.flags & kVaryAlpha) fields -= 1;  // alpha_attr is in the header
    if (t.flags & kEmissiveTextured) fields -= 1;  // emissive_uv_attr too
    if ((t.flags & kTextured) && (t.flags & kVaryAlpha)) fields -= 1;  // alpha, listed twice
    return 5 + 3 * (2 + static_cast<size_t>(slots)) + fields;
}

TEST(PackedTriangles, RoundTripOfEveryRecipe) {
    std::mt19937 rng(11);
    const std::vector<Recipe> recipes = all_recipes();
    // (unlit, lit, lit smooth) x colour x texture x MASK alpha x (no, plain,
    // textured emission), and the shared emissive uv where there is a texture.
    EXPECT_EQ(recipes.size(), 3u * 2 * 2 * 2 * 3 + 3 * 2 * 2);
    PackedTriangles packed;
    for (int frame = 0; frame < 3; ++frame) {  // the arena is reused
        packed.clear();
        std::vector<ScreenTriangle> in;
        std::vector<int> used;
        size_t words = 0;
        for (int i = 0; i < 4000; ++i) {
            const Recipe r = recipes[rng() % recipes.size()];
            ScreenTriangle t;
            const int slots = random_triangle(rng, r, t);
            ASSERT_EQ(used_attribs(t), slots);
            words += expected_words(t, slots);
            packed.push(t);
            in.push_back(t);
            used.push_back(slots);
        }
        ASSERT_EQ(packed.size(), in.size());
        EXPECT_EQ(packed.words(), words);
        for (size_t i = 0; i < in.size(); ++i) {
            ScreenTriangle out;
            std::memset(&out, 0x5A, sizeof out);
            packed.unpack(packed.offset(i), out);
            ASSERT_TRUE(same_drawn_fields(in[i], out, used[i])) << "triangle " << i;
            const PackedHeader h = packed[i];
            EXPECT_EQ(h.x0, in[i].x0);
            EXPECT_EQ(h.y1, in[i].y1);
        }
    }
}

// Truncating (a flush re-running setup) forgets the tail; what is pushed
// after it comes back as pushed.
TEST(PackedTriangles, TruncateThenPush) {
    std::mt19937 rng(5);
    const std::vector<Recipe> recipes = all_recipes();
    PackedTriangles packed;
    std::vector<ScreenTriangle> in(30);
    std::vector<int> used(in.size());
    for (size_t i = 0; i < in.size(); ++i)
        used[i] = random_triangle(rng, recipes[rng() % recipes.size()], in[i]), packed.push(in[i]);
    packed.truncate(12);
    ASSERT_EQ(packed.size(), 12u);
    for (size_t i = 12; i < in.size(); ++i)
        used[i] = random_triangle(rng, recipes[rng() % recipes.size()], in[i]), packed.push(in[i]);
    for (size_t i = 0; i < in.size(); ++i) {
        ScreenTriangle out;
        std::memset(&out, 0x5A, sizeof out);
        packed.unpack(packed.offset(i), out);
        ASSERT_TRUE(same_drawn_fields(in[i], out, used[i])) << "triangle " << i;
    }
}

// raster_tile unpacks a tile's triangles into one ScreenTriangle through
// PackedTriangles::Run (one instance per recipe, the fields a recipe does
// not store written only when the recipe changes): through runs of one
// recipe, strict alternation of two and a change at every triangle, each
// comes out byte for byte as the general unpack gives it in a fresh one
// (every field, the slots the loops read; the slots past those are left
// untouched either way), and as pushed (every field the kernels read).
enum class Order { Runs, Alternating, EveryTriangle };

void check_run_unpack(Order order, unsigned seed) {
    std::mt19937 rng(seed);
    const std::vector<Recipe> recipes = all_recipes();
    PackedTriangles packed;
    std::vector<ScreenTriangle> in;
    std::vector<int> used;
    Recipe r = recipes[0], other = recipes[1];
    size_t changes = 0;
    for (int i = 0; i < 3000; ++i) {
        const Recipe before = r;
        switch (order) {
            case Order::Runs:
                if (rng() % 4 == 0) r = recipes[rng() % recipes.size()];
                break;
            case Order::Alternating:
                if (i % 200 == 0) other = recipes[rng() % recipes.size()];  // a new pair now and then
                std::swap(r, other);
                break;
            case Order::EveryTriangle:
                while (r.flags == before.flags) r = recipes[rng() % recipes.size()];
        }
        changes += r.flags != before.flags;
        ScreenTriangle t;
        used.push_back(random_triangle(rng, r, t));
        packed.push(t);
        in.push_back(t);
    }
    EXPECT_GT(changes, order == Order::Runs ? 300u : 2500u);  // the order asked for
    ScreenTriangle reused;
    std::memset(&reused, 0x5A, sizeof reused);
    PackedTriangles::Run run;
    constexpr size_t kFields = offsetof(ScreenTriangle, rho);
    constexpr size_t kFieldsEnd = offsetof(ScreenTriangle, short_edges_left) + 1;  // not the padding
    for (size_t i = 0; i < packed.size(); ++i) {
        ScreenTriangle fresh;
        std::memset(&fresh, 0x5A, sizeof fresh);
        packed.unpack(packed.offset(i), fresh);
        packed.unpack(packed.offset(i), reused, run);
        ASSERT_EQ(run.recipe, in[i].flags) << "triangle " << i;
        ASSERT_TRUE(same_drawn_fields(in[i], reused, used[i])) << "triangle " << i;
        const auto* a = reinterpret_cast<const unsigned char*>(&fresh);
        const auto* b = reinterpret_cast<const unsigned char*>(&reused);
        ASSERT_EQ(std::memcmp(a + kFields, b + kFields, kFieldsEnd - kFields), 0) << "triangle " << i;
        for (int v = 0; v < 3; ++v) {
            ASSERT_EQ(bits(fresh.v[v].x), bits(reused.v[v].x)) << "triangle " << i;
            ASSERT_EQ(bits(fresh.v[v].y), bits(reused.v[v].y)) << "triangle " << i;
            for (int k = 0; k < read_slots(used[i]); ++k)
                ASSERT_EQ(bits(fresh.v[v].a[k]), bits(reused.v[v].a[k])) << "triangle " << i << " slot " << k;
        }
    }
}

TEST(PackedTriangles, RunUnpackEqualsFreshInRunsOfOneRecipe) { check_run_unpack(Order::Runs, 23); }
TEST(PackedTriangles, RunUnpackEqualsFreshAlternating) { check_run_unpack(Order::Alternating, 29); }
TEST(PackedTriangles, RunUnpackEqualsFreshChangingEveryTriangle) { check_run_unpack(Order::EveryTriangle, 31); }

// Every recipe's own instance, each in a run of its own, into one reused
// triangle: bit for bit as pushed.
TEST(PackedTriangles, RunUnpackOfEveryRecipe) {
    std::mt19937 rng(37);
    PackedTriangles packed;
    std::vector<ScreenTriangle> in;
    std::vector<int> used;
    for (const Recipe& r : all_recipes())
        for (int i = 0; i < 16; ++i) {
            ScreenTriangle t;
            used.push_back(random_triangle(rng, r, t));
            packed.push(t);
            in.push_back(t);
        }
    ScreenTriangle out;
    std::memset(&out, 0x5A, sizeof out);
    PackedTriangles::Run run;
    for (size_t i = 0; i < in.size(); ++i) {
        packed.unpack(packed.offset(i), out, run);
        ASSERT_TRUE(same_drawn_fields(in[i], out, used[i])) << "triangle " << i;
    }
}

// The sizes docs/tiling.md quotes, by hand: header 20 bytes, then per vertex
// 4 x (2 + slots), then the recipe's fields (rho 12, face normal 12, ...).
TEST(PackedTriangles, BytesOfTheCommonRecipes) {
    EXPECT_EQ(4 * packed_words(kLit | kSmoothNormal, 7), 20u + 3 * 4 * 9 + 12);  // sphere grid: 140
    EXPECT_EQ(4 * packed_words(0, 1), 20u + 3 * 4 * 3 + 12);                       // flat, constant: 68
    EXPECT_EQ(4 * packed_words(kVaryColor, 4), 20u + 3 * 4 * 6);                   // vertex mode: 92
    EXPECT_EQ(4 * packed_words(kLit, 4), 20u + 3 * 4 * 6 + 12 + 12);               // Cornell pixel: 116
    // Textured, lit, smooth normals: rho, texture + 4 gradients + cutoff, alpha, zinv's 2 gradients.
    EXPECT_EQ(4 * packed_words(kLit | kSmoothNormal | kTextured, 9), 20u + 3 * 4 * 11 + 12 + 24 + 4 + 8);  // 200
}

}  // namespace
}  // namespace raster
