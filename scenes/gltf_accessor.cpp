#include "scenes/gltf_accessor.h"

#include <cmath>
#include <cstring>

namespace raster::gltf {

namespace {

[[noreturn]] void fail(const std::string& message) { throw AccessorError{message}; }

int component_size(int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    }
    return 0;
}

int type_components(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR: return 1;
        case TINYGLTF_TYPE_VEC2: return 2;
        case TINYGLTF_TYPE_VEC3: return 3;
        case TINYGLTF_TYPE_VEC4: return 4;
    }
    return 0;  // matrices: never a vertex attribute we read
}

// A run of `count` elements of `element_size` bytes, `stride` apart, proven
// to lie inside its buffer view and buffer.
struct ByteRun {
    const uint8_t* first = nullptr;
    size_t stride = 0;
};

// All arithmetic in uint64_t after checking each term, so that no sum or
// product can wrap around and pass a check it should fail.
ByteRun checked_run(const tinygltf::Model& model, int view_index, uint64_t offset, uint64_t count,
                    uint64_t element_size, uint64_t explicit_stride, const std::string& what) {
    if (view_index < 0 || static_cast<size_t>(view_index) >= model.bufferViews.size())
        fail(what + ": buffer view " + std::to_string(view_index) + " does not exist");
    const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(view_index)];
    if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= model.buffers.size())
        fail(what + ": buffer view " + std::to_string(view_index) + " names buffer " +
             std::to_string(view.buffer) + ", which does not exist");
    const tinygltf::Buffer& buffer = model.buffers[static_cast<size_t>(view.buffer)];
    const uint64_t buffer_size = buffer.data.size();
    if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset)
        fail(what + ": buffer view " + std::to_string(view_index) + " (offset " +
             std::to_string(view.byteOffset) + ", length " + std::to_string(view.byteLength) +
             ") runs past its buffer of " + std::to_string(buffer_size) + " bytes");
    const uint64_t stride = explicit_stride ? explicit_stride : element_size;
    if (stride < element_size)
        fail(what + ": byteStride " + std::to_string(stride) + " is smaller than an element (" +
             std::to_string(element_size) + " bytes)");
    if (count > 0) {
        // Needed: offset + (count - 1) * stride + element_size <= byteLength.
        const uint64_t length = view.byteLength;
        bool fits = offset <= length && element_size <= length - offset &&
                    (count - 1) <= (length - offset - element_size) / stride;
        if (!fits)
            fail(what + ": " + std::to_string(count) + " elements at offset " +
                 std::to_string(offset) + " (stride " + std::to_string(stride) +
                 ") run past buffer view " + std::to_string(view_index) + " of " +
                 std::to_string(length) + " bytes");
    }
    ByteRun run;
    run.first = buffer.data.data() + view.byteOffset + (count > 0 ? offset : 0);
    run.stride = static_cast<size_t>(stride);
    return run;
}

template <typename T>
T load(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);  // glTF data need not be aligned for us
    return v;
}

// One component as a float, per the glTF rules for normalized integers.
float decode_component(const uint8_t* p, int component_type, bool normalized) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            float v = load<int8_t>(p);
            return normalized ? std::max(v / 127.0f, -1.0f) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            float v = load<uint8_t>(p);
            return normalized ? v / 255.0f : v;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            float v = load<int16_t>(p);
            return normalized ? std::max(v / 32767.0f, -1.0f) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            float v = load<uint16_t>(p);
            return normalized ? v / 65535.0f : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            double v = load<uint32_t>(p);
            return static_cast<float>(normalized ? v / 4294967295.0 : v);
        }
    }
    return 0.0f;
}

uint32_t decode_index(const uint8_t* p, int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return load<uint8_t>(p);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<uint32_t>(p);
    }
    return 0;
}

bool is_index_type(int component_type) {
    return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
           component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

const tinygltf::Accessor& accessor_at(const tinygltf::Model& model, int index, const std::string& what) {
    if (index < 0 || static_cast<size_t>(index) >= model.accessors.size())
        fail(what + ": accessor " + std::to_string(index) + " does not exist");
    const tinygltf::Accessor& a = model.accessors[static_cast<size_t>(index)];
    if (a.count > kMaxAccessorElements)
        fail(what + ": accessor " + std::to_string(index) + " claims " + std::to_string(a.count) +
             " elements (more than this loader accepts)");
    return a;
}

// The sparse substitution: values[k] replaces element indices[k]. `write`
// receives (element, bytes of the replacement value).
template <typename Write>
void apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& a, uint64_t element_size,
                  const std::string& what, Write write) {
    const auto& sparse = a.sparse;
    if (sparse.count < 1 || static_cast<uint64_t>(sparse.count) > a.count)
        fail(what + ": sparse count " + std::to_string(sparse.count) + " is not in [1, " +
             std::to_string(a.count) + "]");
    if (!is_index_type(sparse.indices.componentType))
        fail(what + ": sparse indices have component type " +
             std::to_string(sparse.indices.componentType) + " (expected an unsigned integer type)");
    if (sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0)
        fail(what + ": negative sparse byteOffset");
    const uint64_t n = static_cast<uint64_t>(sparse.count);
    const int index_size = component_size(sparse.indices.componentType);
    // Sparse index and value views are tightly packed (byteStride is not allowed there).
    ByteRun indices = checked_run(model, sparse.indices.bufferView,
                                  static_cast<uint64_t>(sparse.indices.byteOffset), n, index_size, 0,
                                  what + " (sparse indices)");
    ByteRun values = checked_run(model, sparse.values.bufferView,
                                 static_cast<uint64_t>(sparse.values.byteOffset), n, element_size, 0,
                                 what + " (sparse values)");
    for (uint64_t k = 0; k < n; ++k) {
        uint32_t element = decode_index(indices.first + k * indices.stride, sparse.indices.componentType);
        if (element >= a.count)
            fail(what + ": sparse index " + std::to_string(element) + " is past the accessor's " +
                 std::to_string(a.count) + " elements");
        write(element, values.first + k * values.stride);
    }
}

// The bytes per element and the stride the accessor's buffer view asks for.
uint64_t view_stride(const tinygltf::Model& model, const tinygltf::Accessor& a) {
    if (a.bufferView < 0 || static_cast<size_t>(a.bufferView) >= model.bufferViews.size()) return 0;
    return model.bufferViews[static_cast<size_t>(a.bufferView)].byteStride;
}

}  // namespace

Bytes view_bytes(const tinygltf::Model& model, int view_index, const std::string& what) {
    ByteRun run = checked_run(model, view_index, 0, 0, 1, 0, what);
    const tinygltf::BufferView& view = model.bufferViews[static_cast<size_t>(view_index)];
    return {run.first, view.byteLength};
}

FloatData read_floats(const tinygltf::Model& model, int index, unsigned allowed_components,
                      const char* what_name) {
    const std::string what = what_name;
    const tinygltf::Accessor& a = accessor_at(model, index, what);
    const int components = type_components(a.type);
    if (components == 0 || !(allowed_components & (1u << components)))
        fail(what + ": accessor " + std::to_string(index) + " has an unsupported type " +
             std::to_string(a.type));
    const int csize = component_size(a.componentType);
    if (csize == 0)
        fail(what + ": accessor " + std::to_string(index) + " has an unknown component type " +
             std::to_string(a.componentType));
    const uint64_t element_size = static_cast<uint64_t>(csize) * components;

    FloatData out;
    out.components = components;
    out.count = a.count;
    out.values.assign(a.count * static_cast<size_t>(components), 0.0f);  // no buffer view: zeros
    auto put = [&](size_t element, const uint8_t* bytes) {
        for (int c = 0; c < components; ++c)
            out.values[element * components + c] =
                decode_component(bytes + c * csize, a.componentType, a.normalized);
    };
    if (a.bufferView >= 0) {
        ByteRun run = checked_run(model, a.bufferView, a.byteOffset, a.count, element_size,
                                  view_stride(model, a), what);
        for (size_t i = 0; i < a.count; ++i) put(i, run.first + i * run.stride);
    }
    if (a.sparse.isSparse) apply_sparse(model, a, element_size, what, put);
    for (float v : out.values)
        if (!std::isfinite(v))
            fail(what + ": accessor " + std::to_string(index) + " holds a NaN or infinite value");
    return out;
}

std::vector<uint32_t> read_indices(const tinygltf::Model& model, int index) {
    const std::string what = "indices";
    const tinygltf::Accessor& a = accessor_at(model, index, what);
    if (a.type != TINYGLTF_TYPE_SCALAR || !is_index_type(a.componentType))
        fail("indices: accessor " + std::to_string(index) +
             " is not a SCALAR of unsigned bytes, shorts or ints");
    const int csize = component_size(a.componentType);
    std::vector<uint32_t> out(a.count, 0);
    auto put = [&](size_t element, const uint8_t* bytes) {
        out[element] = decode_index(bytes, a.componentType);
    };
    if (a.bufferView >= 0) {
        ByteRun run = checked_run(model, a.bufferView, a.byteOffset, a.count, csize,
                                  view_stride(model, a), what);
        for (size_t i = 0; i < a.count; ++i) put(i, run.first + i * run.stride);
    }
    if (a.sparse.isSparse) apply_sparse(model, a, csize, what, put);
    return out;
}

}  // namespace raster::gltf
