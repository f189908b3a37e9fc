#include "apps/viewer/window.h"

#include <SDL.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "apps/viewer/script.h"

namespace raster::viewer {

namespace {
using Clock = std::chrono::steady_clock;

// The window, its renderer and the streaming texture the framebuffer goes into.
class Window {
public:
    // Returns an empty string on success, else SDL's reason.
    std::string open(int width, int height) {
        window_ = SDL_CreateWindow("raster view", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED,
                                   width, height, SDL_WINDOW_RESIZABLE);
        if (!window_) return SDL_GetError();
        renderer_ = SDL_CreateRenderer(window_, -1, 0);
        if (!renderer_) renderer_ = SDL_CreateRenderer(window_, -1, SDL_RENDERER_SOFTWARE);
        if (!renderer_) return SDL_GetError();
        SDL_RenderSetLogicalSize(renderer_, width, height);
        // The framebuffer's packed pixels hold R in the low byte: ABGR8888 as a
        // packed 32-bit format, on either endianness.
        texture_ = SDL_CreateTexture(renderer_, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING,
                                     width, height);
        if (!texture_) return SDL_GetError();
        return {};
    }
    ~Window() {
        if (texture_) SDL_DestroyTexture(texture_);
        if (renderer_) SDL_DestroyRenderer(renderer_);
        if (window_) SDL_DestroyWindow(window_);
    }
    void present(const Framebuffer& fb) {
        SDL_UpdateTexture(texture_, nullptr, fb.color.data(), fb.width * 4);
        SDL_RenderClear(renderer_);
        SDL_RenderCopy(renderer_, texture_, nullptr, nullptr);
        SDL_RenderPresent(renderer_);
    }
    void title(const std::string& text) { SDL_SetWindowTitle(window_, text.c_str()); }

private:
    SDL_Window* window_ = nullptr;
    SDL_Renderer* renderer_ = nullptr;
    SDL_Texture* texture_ = nullptr;
};

// Frame time and rate for the title, averaged over about a quarter second.
class FrameMeter {
public:
    // Returns true when the title is due for an update.
    bool add(double render_ms) {
        auto now = Clock::now();
        if (frames_ == 0 && render_sum_ == 0.0) start_ = now;
        ++frames_;
        render_sum_ += render_ms;
        double span = std::chrono::duration<double>(now - start_).count();
        if (span < 0.25) return false;
        ms_ = render_sum_ / frames_;
        fps_ = frames_ / span;
        frames_ = 0;
        render_sum_ = 0.0;
        start_ = now;
        return true;
    }
    std::string text(const ViewState& s) const {
        char threads[64];
        if (s.path == Path::Tiled)
            std::snprintf(threads, sizeof threads, "%d thread%s", s.threads, s.threads == 1 ? "" : "s");
        else  // [ and ] still set the tiled path's count
            std::snprintf(threads, sizeof threads, "1 thread (tiled: %d)", s.threads);
        char buf[192];
        std::snprintf(buf, sizeof buf, "raster view | %.2f ms | %.1f fps | %s | %s | %s", ms_, fps_,
                      path_name(s.path), threads, mode_name(s.mode));
        return buf;
    }

private:
    Clock::time_point start_ = Clock::now();
    int frames_ = 0;
    double render_sum_ = 0.0;
    double ms_ = 0.0, fps_ = 0.0;
};

// SDL_Init and SDL_Quit.
struct SdlVideo {
    bool ok = false;
    SdlVideo() { ok = SDL_Init(SDL_INIT_VIDEO) == 0; }
    ~SdlVideo() {
        if (ok) SDL_Quit();
    }
};

bool headless_driver() {
    const char* d = SDL_GetCurrentVideoDriver();
    return d && (std::strcmp(d, "dummy") == 0 || std::strcmp(d, "offscreen") == 0);
}

void save(Session& session, const std::string& file) {
    std::string path = file.empty() ? session.next_screenshot_name() : file;
    session.screenshot(path);
    std::printf("raster view: saved %s (%s)\n", path.c_str(), session.camera_flags().c_str());
    std::fflush(stdout);
}

// True when the window was asked to close.
bool pump_quit() {
    SDL_Event e;
    bool quit = false;
    while (SDL_PollEvent(&e))
        if (e.type == SDL_QUIT) quit = true;
    return quit;
}

void run_scripted(Session& session, const std::vector<ScriptLine>& lines, Window* window) {
    // On a real display every simulated frame is rendered and shown (as fast
    // as it renders, not in real time); under dummy/offscreen the window (if
    // any) gets a frame per script line only.
    const bool every_frame = window && !headless_driver();
    FrameMeter meter;
    bool quit = false;
    auto show = [&] {
        double ms = session.render();
        window->present(session.framebuffer());
        if (meter.add(ms)) window->title(meter.text(session.controller().state()));
        if (pump_quit()) quit = true;
    };
    ScriptHooks hooks;
    if (every_frame) hooks.frame = [&] {
        show();
        return !quit;
    };
    hooks.renderer = [&] { session.update_renderer(); };
    hooks.screenshot = [&](const ScriptLine& l) { save(session, l.file); };
    if (window && !every_frame) hooks.line_done = [&](const ScriptLine&) { show(); };
    constexpr float kFrame = 1.0f / 60.0f;  // simulated frame time
    run_script(lines, session.controller(), kFrame, hooks);
}

void run_interactive(Session& session, Window& window) {
    std::vector<std::string> held;
    FrameMeter meter;
    auto last = Clock::now();
    for (;;) {
        SDL_Event e;
        bool quit = false;
        while (SDL_PollEvent(&e)) {
            if (e.type == SDL_QUIT) quit = true;
            if (e.type == SDL_WINDOWEVENT && e.window.event == SDL_WINDOWEVENT_FOCUS_LOST) held.clear();
            if (e.type != SDL_KEYDOWN && e.type != SDL_KEYUP) continue;
            const std::string name = SDL_GetKeyName(e.key.keysym.sym);
            if (e.type == SDL_KEYUP) {
                held.erase(std::remove(held.begin(), held.end(), name), held.end());
                continue;
            }
            if (e.key.repeat) continue;
            if (Controller::is_hold_key(name)) {
                if (std::find(held.begin(), held.end(), name) == held.end()) held.push_back(name);
                continue;
            }
            switch (session.controller().press(name)) {
                case Action::Quit: quit = true; break;
                case Action::Renderer: session.update_renderer(); break;
                case Action::Screenshot:
                    try {
                        save(session, {});
                    } catch (const cli::UsageError& err) {  // keep the window open
                        std::fprintf(stderr, "raster: %s\n", err.what());
                    }
                    break;
                default: break;
            }
        }
        if (quit) return;
        auto now = Clock::now();
        // Speeds are per second of real time; a stall (a drag, a slow frame)
        // moves at most a quarter second's worth.
        float dt = std::min(0.25f, std::chrono::duration<float>(now - last).count());
        last = now;
        session.controller().step(held, dt);
        double ms = session.render();
        window.present(session.framebuffer());
        if (meter.add(ms)) window.title(meter.text(session.controller().state()));
    }
}
}  // namespace

int run_viewer(const ViewerOptions& options) {
    // Bad input fails before any window opens.
    std::vector<ScriptLine> lines;
    const bool scripted = !options.script.empty();
    if (scripted) lines = load_script(options.script);
    Session session(options);

    {
        SdlVideo video;
        std::unique_ptr<Window> window;
        if (video.ok) {
            window = std::make_unique<Window>();
            if (std::string err = window->open(session.width(), session.height()); !err.empty()) {
                if (!scripted) throw cli::UsageError("view: cannot open a window: " + err);
                window.reset();  // a script needs no display
            }
        } else if (!scripted) {
            throw cli::UsageError(std::string("view: cannot start SDL video: ") + SDL_GetError());
        }
        if (!scripted && headless_driver())
            throw cli::UsageError(std::string("view: no display (SDL video driver '") +
                                  SDL_GetCurrentVideoDriver() + "'); use --script FILE to run headless");
        if (scripted) run_scripted(session, lines, window.get());
        else run_interactive(session, *window);
    }
    if (options.print_camera) {
        std::printf("%s\n", session.camera_flags().c_str());
        std::fflush(stdout);
    }
    return 0;
}

}  // namespace raster::viewer
