// The llvmpipe peer (peer_gl.h). SPEC.md in GL terms:
//  * camera: the vertex shader computes q = R (p - c) and outputs
//    clip = (2 f q.x / W, 2 f q.y / H, near, q.z), i.e. window x, y =
//    f q.xy / q.z + (W, H) / 2 with GL's pixel centres at +0.5. GL's window
//    row y is our image row y, so glReadPixels (bottom row first) returns our
//    rows top first.
//  * depth: glClipControl(ZERO_TO_ONE) makes window depth near / q.z =
//    near * zinv, linear on screen as zinv is; GL clips it to [0, 1], which is
//    exactly q.z >= near (SPEC's near plane). A float depth buffer cleared to
//    0 with GL_GREATER keeps "strictly greater zinv, earlier triangle wins".
//  * lighting and encoding: the fragment shader evaluates SPEC's formula with
//    the interpolated (perspective-correct) position and renormalised normal;
//    RGBA8 stores round(clamp(c) * 255) after SPEC's output encoding (the
//    sRGB curve in the shader for `srgb`); textures SRGB8_ALPHA8 with GL's own
//    mip chain, alpha MASK discarding before the depth test; emission added
//    last (SPEC's E: a per-vertex factor times the emissive texture, bound
//    to texture unit 1).
//  * modes: flat, vertex and pixel as SPEC; points as GL points of size 1
//    (the pixel holding the vertex); wireframe as GL_LINE polygons, whose
//    diamond-exit rule picks some different pixels than SPEC's line stepping.
#include "bench/peer_gl.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#ifdef RASTER_HAVE_GL_PEER
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#endif

namespace raster::peer {

int lp_threads_for(int threads) { return threads <= 1 ? 0 : threads; }

ImageAgreement compare_images(const Framebuffer& a, const Framebuffer& b) {
    ImageAgreement out;
    if (a.width != b.width || a.height != b.height || a.color.empty()) return {1.0, 0.0};
    size_t differing = 0;
    double squared = 0;
    for (size_t i = 0; i < a.color.size(); ++i) {
        bool far = false;
        for (int shift = 0; shift < 24; shift += 8) {
            int d = static_cast<int>((a.color[i] >> shift) & 0xff) - static_cast<int>((b.color[i] >> shift) & 0xff);
            squared += d * d;
            far = far || std::abs(d) > 16;
        }
        differing += far;
    }
    out.frac_gt16 = static_cast<double>(differing) / static_cast<double>(a.color.size());
    const double mse = squared / (3.0 * static_cast<double>(a.color.size()));
    out.psnr_db = mse > 0 ? std::min(kPsnrCapDb, 10.0 * std::log10(255.0 * 255.0 / mse)) : kPsnrCapDb;
    return out;
}

namespace {
// The simulated absence (RASTER_PEER_SIMULATE_MISSING) as a message.
std::string simulated_missing() {
    const char* pkg = std::getenv("RASTER_PEER_SIMULATE_MISSING");
    if (!pkg || !*pkg) return "";
    return std::string("llvmpipe peer unavailable: install Debian package ") + pkg + " (simulated)";
}
}  // namespace

#ifndef RASTER_HAVE_GL_PEER

std::string unavailable_reason() {
    std::string sim = simulated_missing();
    if (!sim.empty()) return sim;
    return "llvmpipe peer not built: install Debian packages libegl-dev and libgl-dev "
           "(libegl-mesa0 and libgl1-mesa-dri to run it), then reconfigure (scripts/setup does both)";
}

std::unique_ptr<LlvmpipePeer> LlvmpipePeer::create(int, std::string& error) {
    error = unavailable_reason();
    return nullptr;
}

#else

namespace {

const char* kVertexShader = R"(#version 450 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_rho;
layout(location = 3) in vec2 a_uv;
layout(location = 4) in vec3 a_line_rho;
layout(location = 5) in vec2 a_alpha;
layout(location = 6) in vec3 a_emissive;
layout(location = 7) in vec2 a_emissive_uv;
uniform mat3 u_R;
uniform vec3 u_c;
uniform float u_f;
uniform vec2 u_size;
uniform float u_near;
uniform int u_mode;  // 0 points, 1 wireframe, 2 flat, 3 vertex, 4 pixel
uniform vec3 u_light_pos, u_power, u_indirect;
out vec3 v_pos;
out vec3 v_normal;
out vec3 v_color;
out vec2 v_uv;
out vec2 v_alpha;
out vec3 v_emissive;
out vec2 v_emissive_uv;
vec3 illumination(vec3 p, vec3 n) {
    vec3 d = u_light_pos - p;
    float r2 = max(dot(d, d), 1e-20);
    float cosine = max(dot(n, d) / sqrt(r2), 0.0);
    return u_power * (cosine * 0.07957747154594767 / r2) + u_indirect;
}
void main() {
    vec3 q = u_R * (a_pos - u_c);
    gl_Position = vec4(2.0 * u_f * q.x / u_size.x, 2.0 * u_f * q.y / u_size.y, u_near, q.z);
    v_pos = a_pos;
    v_normal = a_normal;
    v_uv = a_uv;
    v_alpha = a_alpha;
    v_emissive = a_emissive;
    v_emissive_uv = a_emissive_uv;
    v_color = u_mode == 1 ? a_line_rho : (u_mode == 3 ? a_rho * illumination(a_pos, a_normal) : a_rho);
}
)";

const char* kFragmentShader = R"(#version 450 core
in vec3 v_pos;
in vec3 v_normal;
in vec3 v_color;
in vec2 v_uv;
in vec2 v_alpha;  // alpha factor, MASK cutoff (-1: opaque)
in vec3 v_emissive;
in vec2 v_emissive_uv;
uniform int u_mode;
uniform bool u_textured;
uniform bool u_emissive_textured;
uniform sampler2D u_emissive_tex;
uniform bool u_srgb;
uniform sampler2D u_tex;
uniform vec3 u_light_pos, u_power, u_indirect;
out vec4 o_color;
void main() {
    vec3 c = v_color;
    float alpha = v_alpha.x;  // baseColorFactor.a x COLOR_0.a, interpolated
    if (u_textured && u_mode >= 2) {
        vec4 t = texture(u_tex, v_uv);
        alpha *= t.a;
        c *= t.rgb;
    }
    if (u_mode >= 2 && alpha < v_alpha.y) discard;  // SPEC: MASK, before the depth test
    if (u_mode == 4) {
        float len2 = dot(v_normal, v_normal);
        vec3 n = v_normal * inversesqrt(max(len2, 1e-30));
        vec3 d = u_light_pos - v_pos;
        float r2 = max(dot(d, d), 1e-20);
        float cosine = max(dot(n, d) / sqrt(r2), 0.0);
        c *= u_power * (cosine * 0.07957747154594767 / r2) + u_indirect;
    }
    if (u_mode >= 2)
        c += v_emissive * (u_emissive_textured ? texture(u_emissive_tex, v_emissive_uv).rgb : vec3(1.0));
    c = clamp(c, 0.0, 1.0);
    if (u_srgb) c = mix(1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, 12.92 * c, lessThanEqual(c, vec3(0.0031308)));
    o_color = vec4(c, 1.0);
}
)";

// Floats per vertex: position 3, normal 3, rho 3, uv 2, the triangle's mean
// rho 3 (wireframe colour, soup uploads only), alpha and MASK cutoff 2, emissive 3, emissive uv 2.
constexpr int kVertexFloats = 21;

int mode_index(Mode mode) {
    switch (mode) {
        case Mode::Points: return 0;
        case Mode::Wireframe: return 1;
        case Mode::Flat: return 2;
        case Mode::Vertex: return 3;
        case Mode::Pixel: break;
    }
    return 4;
}

GLint gl_wrap(Wrap w) {
    switch (w) {
        case Wrap::ClampToEdge: return GL_CLAMP_TO_EDGE;
        case Wrap::MirroredRepeat: return GL_MIRRORED_REPEAT;
        case Wrap::Repeat: break;
    }
    return GL_REPEAT;
}

GLint gl_min_filter(const Texture& t) {
    const bool linear = t.min == Filter::Linear;
    switch (t.mip) {
        case MipMode::None: return linear ? GL_LINEAR : GL_NEAREST;
        case MipMode::Nearest: return linear ? GL_LINEAR_MIPMAP_NEAREST : GL_NEAREST_MIPMAP_NEAREST;
        case MipMode::Linear: break;
    }
    return linear ? GL_LINEAR_MIPMAP_LINEAR : GL_NEAREST_MIPMAP_LINEAR;
}

// The one place that knows what a Texture holds: level 0 as SRGB8_ALPHA8
// (RGBA8, R in the low byte: GL_RGBA bytes on a little-endian machine), the
// chain made by GL itself (glGenerateMipmap, as an OpenGL renderer of SPEC
// would), and the glTF sampler's filters and wraps.
GLuint upload_texture(const Texture& t) {
    GLuint id = 0;
    glGenTextures(1, &id);
    glBindTexture(GL_TEXTURE_2D, id);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    const uint32_t white = 0xffffffffu;  // core/ samples an empty texture as white
    const bool empty = t.empty();
    const std::vector<uint32_t> image = t.image();  // level 0 row-major (core/ stores it in tiles)
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, empty ? 1 : t.width, empty ? 1 : t.height, 0, GL_RGBA,
                 GL_UNSIGNED_BYTE, empty ? &white : image.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, gl_min_filter(t));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, t.mag == Filter::Linear ? GL_LINEAR : GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, gl_wrap(t.wrap_s));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, gl_wrap(t.wrap_t));
    return id;
}

GLuint compile(GLenum kind, const char* source, std::string& error) {
    GLuint s = glCreateShader(kind);
    glShaderSource(s, 1, &source, nullptr);
    glCompileShader(s);
    GLint ok = 0;
    glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        char log[1024] = {};
        glGetShaderInfoLog(s, sizeof log, nullptr, log);
        error = std::string("llvmpipe peer: shader does not compile: ") + log;
    }
    return s;
}

struct DrawRange {
    GLint first;
    GLsizei count;
    int32_t texture;
    int32_t emissive_texture;
};

class GlPeer final : public LlvmpipePeer {
public:
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;

    ~GlPeer() override {
        if (context != EGL_NO_CONTEXT) {
            release_gl();
            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            eglDestroyContext(display, context);
        }
        if (display != EGL_NO_DISPLAY) eglTerminate(display);
    }

    bool prepare(const Scene& scene, const RenderSettings& s, int width, int height, std::string& error) override {
        release_gl();
        width_ = width;
        height_ = height;
        mode_ = s.mode;
        if (!make_program(error)) return false;
        set_uniforms(s, width, height);
        upload_vertices(scene);
        for (const Texture& t : scene.textures) textures_.push_back(upload_texture(t));
        make_framebuffer(width, height);
        if (glGetError() != GL_NO_ERROR || glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
            error = "llvmpipe peer: cannot set up the GL framebuffer";
            return false;
        }
        return true;
    }

    void render() override {
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glViewport(0, 0, width_, height_);
        glClearColor(0, 0, 0, 1);
        glClearDepth(0.0);
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
        const GLenum primitive = mode_ == Mode::Points ? GL_POINTS : GL_TRIANGLES;
        for (const DrawRange& r : ranges_) {
            const bool textured = r.texture >= 0 && r.texture < static_cast<int32_t>(textures_.size());
            const bool emissive_textured =
                r.emissive_texture >= 0 && r.emissive_texture < static_cast<int32_t>(textures_.size());
            glUniform1i(u_textured_, textured);
            glUniform1i(u_emissive_textured_, emissive_textured);
            if (emissive_textured) {
                glActiveTexture(GL_TEXTURE1);
                glBindTexture(GL_TEXTURE_2D, textures_[r.emissive_texture]);
                glActiveTexture(GL_TEXTURE0);
            }
            if (textured) glBindTexture(GL_TEXTURE_2D, textures_[r.texture]);
            if (indexed_)
                glDrawElements(primitive, r.count, GL_UNSIGNED_INT,
                               reinterpret_cast<const void*>(static_cast<size_t>(r.first) * sizeof(uint32_t)));
            else
                glDrawArrays(primitive, r.first, r.count);
        }
        glFinish();
    }

    void read(Framebuffer& fb) override {
        fb.resize(width_, height_);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glReadPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, fb.color.data());
        glReadPixels(0, 0, width_, height_, GL_DEPTH_COMPONENT, GL_FLOAT, fb.depth.data());
        for (float& d : fb.depth) d /= near_;  // window depth is near * zinv
    }

private:
    GLuint program_ = 0, vao_ = 0, vbo_ = 0, ebo_ = 0, fbo_ = 0, color_rb_ = 0, depth_rb_ = 0;
    bool indexed_ = false;  // ranges_ count indices into ebo_, else vertices of a soup
    GLint u_textured_ = -1, u_emissive_textured_ = -1;
    std::vector<GLuint> textures_;
    std::vector<DrawRange> ranges_;
    int width_ = 0, height_ = 0;
    float near_ = 1e-3f;
    Mode mode_ = Mode::Pixel;

    void release_gl() {
        if (!textures_.empty()) glDeleteTextures(static_cast<GLsizei>(textures_.size()), textures_.data());
        textures_.clear();
        ranges_.clear();
        if (program_) glDeleteProgram(program_);
        if (vbo_) glDeleteBuffers(1, &vbo_);
        if (ebo_) glDeleteBuffers(1, &ebo_);
        if (vao_) glDeleteVertexArrays(1, &vao_);
        if (fbo_) glDeleteFramebuffers(1, &fbo_);
        if (color_rb_) glDeleteRenderbuffers(1, &color_rb_);
        if (depth_rb_) glDeleteRenderbuffers(1, &depth_rb_);
        program_ = vao_ = vbo_ = ebo_ = fbo_ = color_rb_ = depth_rb_ = 0;
    }

    bool make_program(std::string& error) {
        GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader, error);
        GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader, error);
        program_ = glCreateProgram();
        glAttachShader(program_, vs);
        glAttachShader(program_, fs);
        glLinkProgram(program_);
        glDeleteShader(vs);
        glDeleteShader(fs);
        GLint ok = 0;
        glGetProgramiv(program_, GL_LINK_STATUS, &ok);
        if (!ok && error.empty()) error = "llvmpipe peer: shaders do not link";
        glUseProgram(program_);
        u_textured_ = glGetUniformLocation(program_, "u_textured");
        u_emissive_textured_ = glGetUniformLocation(program_, "u_emissive_textured");
        return error.empty();
    }

    void set_uniforms(const RenderSettings& s, int width, int height) {
        near_ = s.near;
        auto loc = [&](const char* name) { return glGetUniformLocation(program_, name); };
        glUniformMatrix3fv(loc("u_R"), 1, GL_FALSE, &s.camera.rotation[0][0]);  // both column-major
        glUniform3fv(loc("u_c"), 1, &s.camera.position.x);
        glUniform1f(loc("u_f"), s.camera.focal);
        glUniform2f(loc("u_size"), static_cast<float>(width), static_cast<float>(height));
        glUniform1f(loc("u_near"), s.near);
        glUniform1i(loc("u_mode"), mode_index(s.mode));
        glUniform1i(loc("u_srgb"), s.encoding == Encoding::Srgb);
        glUniform3fv(loc("u_light_pos"), 1, &s.light.position.x);
        glUniform3fv(loc("u_power"), 1, &s.light.power.x);
        glUniform3fv(loc("u_indirect"), 1, &s.light.indirect.x);
        glUniform1i(loc("u_tex"), 0);
        glUniform1i(loc("u_emissive_tex"), 1);
        glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
        glEnable(GL_DEPTH_TEST);
        glDepthFunc(GL_GREATER);
        glPolygonMode(GL_FRONT_AND_BACK, s.mode == Mode::Wireframe ? GL_LINE : GL_FILL);
        glDisable(GL_CULL_FACE);
    }

    // Submission order kept: one draw per run of triangles with the same
    // (base texture, emissive texture); core/ ignores the emissive texture
    // of a triangle that does not emit, so that one binds none.
    void add_to_range(GLint first, GLsizei count, int32_t texture, const glm::vec3& emissive, int32_t emissive_texture) {
        if (emissive == glm::vec3(0.0f)) emissive_texture = -1;
        if (ranges_.empty() || ranges_.back().texture != texture || ranges_.back().emissive_texture != emissive_texture)
            ranges_.push_back({first, 0, texture, emissive_texture});
        ranges_.back().count += count;
    }

    // The scene's vertex arrays and indices as they are: llvmpipe shares
    // vertices between triangles as the scene does.
    void indexed_vertices(const Scene& scene, std::vector<float>& data, std::vector<uint32_t>& indices) {
        for (const Mesh& mesh : scene.meshes()) {
            const auto base = static_cast<uint32_t>(data.size() / kVertexFloats);
            const Material& m = mesh.material;
            for (size_t i = 0; i < mesh.vertex_count(); ++i) {
                const glm::vec3 p = mesh.positions[i], n = mesh.normals[i], rho = mesh.colors[i], e = m.emissive;
                const glm::vec2 uv = mesh.uvs.empty() ? glm::vec2(0.0f) : mesh.uvs[i];
                const glm::vec2 euv = mesh.emissive_uvs.empty() ? glm::vec2(0.0f) : mesh.emissive_uvs[i];
                const float color_alpha = mesh.color_alpha.empty() ? 1.0f : mesh.color_alpha[i];
                const float v[kVertexFloats] = {p.x, p.y, p.z, n.x, n.y, n.z, rho.r, rho.g, rho.b, uv.x, uv.y,
                                                rho.r, rho.g, rho.b,  // no line colour: not drawn as lines
                                                m.alpha * color_alpha, m.alpha_cutoff, e.r, e.g, e.b, euv.x, euv.y};
                data.insert(data.end(), v, v + kVertexFloats);
            }
            add_to_range(static_cast<GLint>(indices.size()), static_cast<GLsizei>(mesh.indices.size()), m.texture,
                         m.emissive, m.emissive_texture);
            for (uint32_t index : mesh.indices) indices.push_back(base + index);
        }
    }

    // Wireframe lines take the triangle's mean rho, which a vertex shared
    // between triangles cannot carry: 3 vertices of its own per triangle.
    void soup_vertices(const Scene& scene, std::vector<float>& data) {
        data.reserve(scene.triangle_count() * 3 * kVertexFloats);
        GLint first = 0;
        scene.for_each_triangle(0, scene.triangle_count(), [&](const Triangle& tri) {
            const glm::vec3 mean_rho = (tri.rho[0] + tri.rho[1] + tri.rho[2]) / 3.0f;
            const glm::vec3 e = tri.emissive;
            for (int i = 0; i < 3; ++i) {
                const float v[kVertexFloats] = {tri.pos[i].x, tri.pos[i].y, tri.pos[i].z,
                                                tri.normal[i].x, tri.normal[i].y, tri.normal[i].z,
                                                tri.rho[i].r, tri.rho[i].g, tri.rho[i].b,
                                                tri.uv[i].x, tri.uv[i].y,
                                                mean_rho.r, mean_rho.g, mean_rho.b,
                                                tri.alpha * tri.color_alpha[i], tri.alpha_cutoff,
                                                e.r, e.g, e.b,
                                                tri.emissive_uv[i].x, tri.emissive_uv[i].y};
                data.insert(data.end(), v, v + kVertexFloats);
            }
            add_to_range(first, 3, tri.texture, e, tri.emissive_texture);
            first += 3;
        });
    }

    void upload_vertices(const Scene& scene) {
        std::vector<float> data;
        std::vector<uint32_t> indices;
        indexed_ = mode_ != Mode::Wireframe;
        if (indexed_) indexed_vertices(scene, data, indices);
        else soup_vertices(scene, data);
        glGenVertexArrays(1, &vao_);
        glBindVertexArray(vao_);
        glGenBuffers(1, &vbo_);
        glBindBuffer(GL_ARRAY_BUFFER, vbo_);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(float)), data.data(), GL_STATIC_DRAW);
        if (indexed_) {
            glGenBuffers(1, &ebo_);
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);  // part of the vertex array's state
            glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(indices.size() * sizeof(uint32_t)),
                         indices.data(), GL_STATIC_DRAW);
        }
        const int sizes[] = {3, 3, 3, 2, 3, 2, 3, 2};
        size_t offset = 0;
        for (GLuint a = 0; a < 8; ++a) {
            glEnableVertexAttribArray(a);
            glVertexAttribPointer(a, sizes[a], GL_FLOAT, GL_FALSE, kVertexFloats * sizeof(float),
                                  reinterpret_cast<const void*>(offset * sizeof(float)));
            offset += sizes[a];
        }
    }

    void make_framebuffer(int width, int height) {
        glGenRenderbuffers(1, &color_rb_);
        glBindRenderbuffer(GL_RENDERBUFFER, color_rb_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
        glGenRenderbuffers(1, &depth_rb_);
        glBindRenderbuffer(GL_RENDERBUFFER, depth_rb_);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, width, height);
        glGenFramebuffers(1, &fbo_);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb_);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb_);
        glActiveTexture(GL_TEXTURE0);
    }
};

bool has_extension(const char* list, const char* name) {
    if (!list) return false;
    const size_t n = std::strlen(name);
    for (const char* p = std::strstr(list, name); p; p = std::strstr(p + 1, name))
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
    return false;
}

}  // namespace

std::unique_ptr<LlvmpipePeer> LlvmpipePeer::create(int lp_threads, std::string& error) {
    if (error = simulated_missing(); !error.empty()) return nullptr;
    // Mesa reads these when the display is initialised (each eglInitialize
    // after eglTerminate creates a new llvmpipe screen and reads them again).
    setenv("LP_NUM_THREADS", std::to_string(std::max(0, lp_threads)).c_str(), 1);
    setenv("LIBGL_ALWAYS_SOFTWARE", "1", 1);
    setenv("GALLIUM_DRIVER", "llvmpipe", 1);
    if (!has_extension(eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS), "EGL_MESA_platform_surfaceless")) {
        error = "llvmpipe peer unavailable: EGL has no surfaceless platform: install Debian package libegl-mesa0";
        return nullptr;
    }
    auto get_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    auto peer = std::make_unique<GlPeer>();
    peer->display = get_display ? get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr) : EGL_NO_DISPLAY;
    EGLint major = 0, minor = 0;
    if (peer->display == EGL_NO_DISPLAY || !eglInitialize(peer->display, &major, &minor)) {
        peer->display = EGL_NO_DISPLAY;
        error = "llvmpipe peer unavailable: cannot open a Mesa surfaceless display: install Debian packages "
                "libegl-mesa0 and libgl1-mesa-dri";
        return nullptr;
    }
    eglBindAPI(EGL_OPENGL_API);
    const EGLint attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    peer->context = eglCreateContext(peer->display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attribs);
    if (peer->context == EGL_NO_CONTEXT ||
        !eglMakeCurrent(peer->display, EGL_NO_SURFACE, EGL_NO_SURFACE, peer->context)) {
        error = "llvmpipe peer unavailable: no OpenGL 4.5 context: install Debian package libgl1-mesa-dri";
        return nullptr;
    }
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    if (!renderer || !std::strstr(renderer, "llvmpipe")) {
        error = std::string("llvmpipe peer unavailable: the GL renderer is '") + (renderer ? renderer : "?") +
                "', not llvmpipe: install Debian package libgl1-mesa-dri";
        return nullptr;
    }
    return peer;
}

std::string unavailable_reason() {
    std::string error;
    LlvmpipePeer::create(0, error);
    return error;
}

#endif

}  // namespace raster::peer
