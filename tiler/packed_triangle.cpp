#include "tiler/packed_triangle.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstddef>
#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace raster {

namespace {
// Which per-triangle fields a recipe stores, in the order they are stored:
// each only when some kernel of the recipe reads it (core/raster.cpp).
constexpr bool has_rho(unsigned f) { return !(f & kVaryColor); }
constexpr bool has_face_normal(unsigned f) { return (f & kLit) && !(f & kSmoothNormal); }
constexpr bool has_texture(unsigned f) { return f & kTextured; }  // texture, its uv gradients, alpha_cutoff
constexpr bool has_alpha(unsigned f) { return f & (kTextured | kVaryAlpha); }
constexpr bool has_mask_cutoff(unsigned f) { return f & kVaryAlpha; }
constexpr bool has_zinv_gradient(unsigned f) { return f & (kTextured | kEmissiveTextured); }
constexpr bool has_emissive(unsigned f) { return f & kEmissive; }
constexpr bool has_emissive_texture(unsigned f) { return f & kEmissiveTextured; }  // its index and uv gradients
// The flags of every field after rho and the face normal: without them,
// unpack has no more to read.
constexpr unsigned kRareFields = kTextured | kVaryAlpha | kEmissive | kEmissiveTextured;
static_assert([] {
    for (unsigned f = 0; f < 128; ++f)
        if (!(f & kRareFields) && (has_texture(f) || has_alpha(f) || has_mask_cutoff(f) || has_zinv_gradient(f) ||
                                   has_emissive(f) || has_emissive_texture(f)))
            return false;
    return true;
}());

// Per recipe (the 7 bits of ShadeFlags), looked up once per triangle: the
// words of its per-triangle fields and where its base uv sits.
struct RecipeInfo {
    uint8_t field_words, uv_attr;
};
constexpr unsigned kRecipes = 128;
static_assert(kVaryAlpha < kRecipes && kEmissiveTextured < kRecipes);
constexpr auto kRecipeInfo = [] {
    std::array<RecipeInfo, kRecipes> info{};
    for (unsigned f = 0; f < kRecipes; ++f) {
        info[f].field_words = static_cast<uint8_t>(
            3 * has_rho(f) + 3 * has_face_normal(f) + 6 * has_texture(f) + has_alpha(f) + has_mask_cutoff(f) +
            2 * has_zinv_gradient(f) + 3 * has_emissive(f) + 5 * has_emissive_texture(f));
        info[f].uv_attr = has_texture(f) ? static_cast<uint8_t>(varying_layout(f).uv) : 0;
    }
    return info;
}();


constexpr size_t kHeaderWords = 5;

struct Writer {
    uint32_t* p;
    void u(uint32_t v) { *p++ = v; }
    void i(int32_t v) { u(std::bit_cast<uint32_t>(v)); }
    void f(float v) { u(std::bit_cast<uint32_t>(v)); }
    void vec3(glm::vec3 v) { f(v.x), f(v.y), f(v.z); }
};

struct Reader {
    const uint32_t* p;
    uint32_t u() { return *p++; }
    int32_t i() { return std::bit_cast<int32_t>(u()); }
    float f() { return std::bit_cast<float>(u()); }
    glm::vec3 vec3() {
        const float x = f(), y = f();
        return {x, y, f()};
    }
};

uint32_t header_bytes(const ScreenTriangle& t, int attribs) {
    const uint32_t flags = t.flags | (t.short_edges_left ? PackedHeader::kShortEdgesLeft : 0);
    const uint32_t slots = static_cast<uint32_t>(attribs) | (t.wide ? PackedHeader::kWide : 0);
    return flags | slots << 8 | uint32_t{t.alpha_attr} << 16 | uint32_t{t.emissive_uv_attr} << 24;
}

// Slots a triangle of n attributes needs restored: core/raster.cpp's loops
// run core/varyings.h's with_attrib_trip(n) (n rounded up to 4, 8,
// kBaseAttribs or kMaxAttribs), and every reader of ScreenVertex::a
// (Edge::init_attribs and attribs_at, then the spans and packed lanes built
// from them) reads slots [0, trip) and no further; the shaders read only the
// recipe's own [0, n). So push copies and unpack restores exactly [0, trip),
// through the same with_attrib_trip, and unpack zeroes [n, trip) as setup
// leaves them (finite, no denormals in the unread lanes); test_packed checks
// a round trip of these slots.
// The arena's slack takes the words past the triangle's own: those past n
// are overwritten by what follows them.
template <int N>
[[gnu::always_inline]] inline void store_slots(const float* a, uint32_t* p) {
    for (int k = 0; k < N; ++k) p[k] = std::bit_cast<uint32_t>(a[k]);
}
// From kWindow + kMaxAttribs - n on: a mask keeping slots [0, n) (ANDed as integers:
// branch-free, vectorised).
constexpr auto kWindow = [] {
    std::array<uint32_t, 2 * kMaxAttribs> w{};
    for (int k = 0; k < kMaxAttribs; ++k) w[k] = ~0u;
    return w;
}();
// Slots [0, N) from p, those from n on 0 (through a local array: what
// lets the compiler vectorise, seeing that a aliases neither p nor keep).
// With AVX2 whole 8- and 4-slot vectors straight into a (GCC 12 otherwise
// bounces the masked slots through a stack copy), the last few scalar.
template <int N>
[[gnu::always_inline]] inline void load_slots(const uint32_t* p, const uint32_t* keep, float* a) {
#if defined(__AVX2__)
    auto at = [](const uint32_t* w) { return reinterpret_cast<const __m256i*>(w); };
    int k = 0;
    for (; k + 8 <= N; k += 8)
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(a + k), _mm256_and_si256(_mm256_loadu_si256(at(p + k)),
                                                                                 _mm256_loadu_si256(at(keep + k))));
    if constexpr (N % 8 >= 4) {
        auto at4 = [](const uint32_t* w) { return reinterpret_cast<const __m128i*>(w); };
        _mm_storeu_si128(reinterpret_cast<__m128i*>(a + k),
                         _mm_and_si128(_mm_loadu_si128(at4(p + k)), _mm_loadu_si128(at4(keep + k))));
        k += 4;
    }
    for (; k < N; ++k) a[k] = std::bit_cast<float>(p[k] & keep[k]);
#else
    uint32_t bits[N];
    for (int k = 0; k < N; ++k) bits[k] = p[k] & keep[k];
    std::memcpy(a, bits, sizeof bits);
#endif
}
}  // namespace


size_t packed_words(unsigned f, int attribs) {
    return kHeaderWords + 3 * (2 + static_cast<size_t>(attribs)) + kRecipeInfo[f % kRecipes].field_words;
}

void PackedTriangles::truncate(size_t n) {
    if (n >= count_) return;
    used_ = n ? offsets_[n] : 0;
    count_ = n;
}

// One instance per recipe, picked by its flags: the recipe's branches (the
// fields stored, the slot count, the trip) are resolved at compile time
// instead of tested for every triangle.
void PackedTriangles::push(const ScreenTriangle& t) {
    using Push = void (PackedTriangles::*)(const ScreenTriangle&);
    static constexpr auto kPushes = []<unsigned... kFlags>(std::integer_sequence<unsigned, kFlags...>) {
        return std::array<Push, kRecipes>{&PackedTriangles::push_recipe<kFlags>...};
    }(std::make_integer_sequence<unsigned, kRecipes>());
    (this->*kPushes[t.flags % kRecipes])(t);
}

template <unsigned kFlags>
void PackedTriangles::push_recipe(const ScreenTriangle& t) {
    constexpr unsigned f = kFlags;
    const int n = used_attribs(f, t.emissive_uv_attr, t.alpha_attr);
    const size_t size = packed_words(f, n);
    if (words_.size() < used_ + size + kSlack) words_.resize(2 * (used_ + size + kSlack));
    if (offsets_.size() <= count_) {
        offsets_.resize(2 * count_ + 64);
        tiles_.resize(offsets_.size());
    }
    // Read once: the stores below (32-bit words) may alias t's 32-bit ints.
    const int32_t x0 = t.x0, y0 = t.y0, x1 = t.x1, y1 = t.y1;
    tiles_[count_] = tile_shift_ >= 0 ? tiles_of_bounds_shift(x0, y0, x1, y1, tile_shift_)
                                      : tiles_of_bounds(x0, y0, x1, y1, tile_);
    offsets_[count_++] = static_cast<uint32_t>(used_);
    Writer w{words_.data() + used_};
    w.i(x0), w.i(y0), w.i(x1), w.i(y1);
    w.u(header_bytes(t, n));
    with_attrib_trip(n, [&](auto trip) {
        for (const ScreenVertex& v : t.v) {
            w.f(v.x), w.f(v.y);
            store_slots<trip()>(v.a, w.p);
            w.p += n;
        }
    });
    if (has_rho(f)) w.vec3(t.rho);
    if (has_face_normal(f)) w.vec3(t.normal);
    if (has_texture(f)) w.i(t.texture), w.f(t.du_dx), w.f(t.du_dy), w.f(t.dv_dx), w.f(t.dv_dy), w.f(t.alpha_cutoff);
    if (has_alpha(f)) w.f(t.alpha);
    if (has_mask_cutoff(f)) w.f(t.mask_cutoff);
    if (has_zinv_gradient(f)) w.f(t.dz_dx), w.f(t.dz_dy);
    if (has_emissive(f)) w.vec3(t.emissive);
    if (has_emissive_texture(f))
        w.i(t.emissive_texture), w.f(t.deu_dx), w.f(t.deu_dy), w.f(t.dev_dx), w.f(t.dev_dy);
    assert(static_cast<size_t>(w.p - (words_.data() + used_)) == size);
    used_ += size;
}

namespace {

// The fields recipe f does not store, as unpack leaves them: 0, the
// texture indices -1.
void reset_absent_fields(unsigned f, ScreenTriangle& t) {
    if (!has_rho(f)) t.rho = glm::vec3(0.0f);
    if (!has_face_normal(f)) t.normal = glm::vec3(0.0f);
    if (!has_texture(f)) t.texture = -1, t.du_dx = t.du_dy = t.dv_dx = t.dv_dy = t.alpha_cutoff = 0.0f;
    if (!has_alpha(f)) t.alpha = 0.0f;
    if (!has_mask_cutoff(f)) t.mask_cutoff = 0.0f;
    if (!has_zinv_gradient(f)) t.dz_dx = t.dz_dy = 0.0f;
    if (!has_emissive(f)) t.emissive = glm::vec3(0.0f);
    if (!has_emissive_texture(f)) t.emissive_texture = -1, t.deu_dx = t.deu_dy = t.dev_dx = t.dev_dy = 0.0f;
}

}  // namespace

// The general decode, every branch at run time (the tests' reference for the
// per-recipe instances below).
void PackedTriangles::unpack(uint32_t offset, ScreenTriangle& t) const {
    const PackedHeader h = header_at(offset);
    Reader r{words_.data() + offset + kHeaderWords};
    t.x0 = h.x0, t.y0 = h.y0, t.x1 = h.x1, t.y1 = h.y1;
    const unsigned f = h.flags & ~PackedHeader::kShortEdgesLeft;
    t.flags = static_cast<uint8_t>(f);
    t.short_edges_left = h.flags & PackedHeader::kShortEdgesLeft;
    t.wide = h.attribs & PackedHeader::kWide;
    t.alpha_attr = h.alpha_attr;
    t.emissive_uv_attr = h.emissive_uv_attr;
    t.uv_attr = kRecipeInfo[f].uv_attr;
    const int n = h.attribs & ~PackedHeader::kWide;
    const uint32_t* keep = kWindow.data() + kMaxAttribs - n;
    with_attrib_trip(n, [&](auto trip) {
        for (ScreenVertex& v : t.v) {
            v.x = r.f(), v.y = r.f();
            load_slots<trip()>(r.p, keep, v.a);
            r.p += n;
        }
    });
    reset_absent_fields(f, t);
    if (has_rho(f)) t.rho = r.vec3();
    if (has_face_normal(f)) t.normal = r.vec3();
    if (!(f & kRareFields)) return;  // the untextured, unmasked, unlit-by-emission recipes: done
    if (has_texture(f))
        t.texture = r.i(), t.du_dx = r.f(), t.du_dy = r.f(), t.dv_dx = r.f(), t.dv_dy = r.f(), t.alpha_cutoff = r.f();
    if (has_alpha(f)) t.alpha = r.f();
    if (has_mask_cutoff(f)) t.mask_cutoff = r.f();
    if (has_zinv_gradient(f)) t.dz_dx = r.f(), t.dz_dy = r.f();
    if (has_emissive(f)) t.emissive = r.vec3();
    if (has_emissive_texture(f))
        t.emissive_texture = r.i(), t.deu_dx = r.f(), t.deu_dy = r.f(), t.dev_dx = r.f(), t.dev_dy = r.f();
}

namespace {

// The slot count in the header's byte word (its second byte, without kWide).
int attrib_count(uint32_t bytes) { return static_cast<int>((bytes >> 8) & 0xFF & ~PackedHeader::kWide); }

// unpack for one recipe (the header's flags == kFlags): the same result.
// Its slot count is a constant unless the recipe has a tail (the emissive
// texture's own uv, MASK's alpha), so the common recipes copy a fixed
// number of slots, masked by a constant window, with no trip dispatch.
template <unsigned kFlags>
void unpack_recipe(const uint32_t* packed, ScreenTriangle& t) {
    constexpr unsigned f = kFlags;
    constexpr bool kTail = f & (kEmissiveTextured | kVaryAlpha);
    static_assert(offsetof(ScreenTriangle, y1) == offsetof(ScreenTriangle, x0) + 3 * sizeof(int32_t) &&
                  offsetof(PackedHeader, x0) == 0 && offsetof(PackedHeader, y1) == 3 * sizeof(int32_t));
    std::memcpy(&t.x0, packed, 4 * sizeof(int32_t));  // x0, y0, x1, y1, adjacent in both
    const uint32_t bytes = packed[kHeaderWords - 1];
    t.flags = static_cast<uint8_t>(f);
    t.uv_attr = kRecipeInfo[f].uv_attr;
    t.short_edges_left = bytes & PackedHeader::kShortEdgesLeft;
    t.wide = (bytes >> 8) & PackedHeader::kWide;
    // alpha_attr, emissive_uv_attr: the header's high bytes, in one store.
    static_assert(offsetof(ScreenTriangle, emissive_uv_attr) == offsetof(ScreenTriangle, alpha_attr) + 1 &&
                  offsetof(PackedHeader, emissive_uv_attr) == offsetof(PackedHeader, alpha_attr) + 1);
    const uint16_t tail_attrs = static_cast<uint16_t>(bytes >> 16);
    std::memcpy(&t.alpha_attr, &tail_attrs, sizeof tail_attrs);
    Reader r{packed + kHeaderWords};
    auto load = [&](auto trip, auto n) {
        const uint32_t* keep = kWindow.data() + kMaxAttribs - n;
        for (ScreenVertex& v : t.v) {
            v.x = r.f(), v.y = r.f();
            load_slots<trip()>(r.p, keep, v.a);
            r.p += n;
        }
    };
    if constexpr (kTail) {
        const int n = attrib_count(bytes);
        with_attrib_trip(n, [&](auto trip) { load(trip, n); });
    } else {
        constexpr int kN = kFixedLayouts[f & kAllFixed].tail;
        assert(attrib_count(bytes) == kN);
        with_attrib_trip(kN, [&](auto trip) { load(trip, std::integral_constant<int, kN>{}); });
    }
    if constexpr (has_rho(f)) t.rho = r.vec3();
    if constexpr (has_face_normal(f)) t.normal = r.vec3();
    if constexpr (has_texture(f))
        t.texture = r.i(), t.du_dx = r.f(), t.du_dy = r.f(), t.dv_dx = r.f(), t.dv_dy = r.f(), t.alpha_cutoff = r.f();
    if constexpr (has_alpha(f)) t.alpha = r.f();
    if constexpr (has_mask_cutoff(f)) t.mask_cutoff = r.f();
    if constexpr (has_zinv_gradient(f)) t.dz_dx = r.f(), t.dz_dy = r.f();
    if constexpr (has_emissive(f)) t.emissive = r.vec3();
    if constexpr (has_emissive_texture(f))
        t.emissive_texture = r.i(), t.deu_dx = r.f(), t.deu_dy = r.f(), t.dev_dx = r.f(), t.dev_dy = r.f();
}

static_assert(PackedTriangles::Run{}.recipe == PackedTriangles::kNoRecipe);

}  // namespace

void PackedTriangles::start_run(int f, ScreenTriangle& t, Run& run) {
    static_assert(kFlagsWord == kHeaderWords - 1 && kFlagsMask == (0xFFu & ~PackedHeader::kShortEdgesLeft));
    static constexpr auto kUnpacks = []<unsigned... kFlags>(std::integer_sequence<unsigned, kFlags...>) {
        return std::array<RecipeUnpack, kRecipes>{&unpack_recipe<kFlags>...};
    }(std::make_integer_sequence<unsigned, kRecipes>());
    reset_absent_fields(static_cast<unsigned>(f), t);
    run.recipe = f;
    run.unpack = kUnpacks[static_cast<unsigned>(f) % kRecipes];
}

}  // namespace raster
