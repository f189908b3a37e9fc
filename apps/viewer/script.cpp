#include "apps/viewer/script.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace raster::viewer {

namespace {
constexpr double kMaxSeconds = 3600.0;

std::string trim(const std::string& s) {
    size_t b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos) return {};
    size_t e = s.find_last_not_of(" \t\r");
    return s.substr(b, e - b + 1);
}

bool iequal(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i) {
        char x = a[i], y = b[i];
        if (x >= 'a' && x <= 'z') x = static_cast<char>(x - 'a' + 'A');
        if (y >= 'a' && y <= 'z') y = static_cast<char>(y - 'a' + 'A');
        if (x != y) return false;
    }
    return true;
}

// The key's name as SDL spells it, or empty when it is not a key the viewer knows.
std::string canonical_key(const std::string& word) {
    static const char* const keys[] = {"Up", "Down", "Left", "Right", "W", "S", "Q", "E", "A", "D",
                                       "I", "K", "J", "L", "U", "O", "1", "2", "3", "4",
                                       "5", "T", "[", "]", "R", "P", "Escape"};
    for (const char* k : keys)
        if (iequal(word, k)) return k;
    return {};
}
}  // namespace

std::vector<ScriptLine> parse_script(const std::string& text, const std::string& name) {
    std::vector<ScriptLine> out;
    std::istringstream in(text);
    std::string raw;
    int number = 0;
    while (std::getline(in, raw)) {
        ++number;
        std::string line = trim(raw);
        if (line.empty() || line[0] == '#') continue;
        auto fail = [&](const std::string& why) {
            throw ScriptError(name + " line " + std::to_string(number) + ": " + why + " ('" + line + "')");
        };
        size_t space = line.find_first_of(" \t");
        std::string word = line.substr(0, space);
        std::string rest = space == std::string::npos ? std::string() : trim(line.substr(space));

        ScriptLine sl;
        sl.line = number;
        if (word == "screenshot") {
            if (rest.empty()) fail("screenshot needs a file name");
            sl.kind = ScriptLine::Kind::Screenshot;
            sl.file = rest;
            out.push_back(sl);
            continue;
        }
        // A trailing comment on a key line.
        if (size_t hash = rest.find('#'); hash != std::string::npos) rest = trim(rest.substr(0, hash));
        sl.key = canonical_key(word);
        if (sl.key.empty())
            fail("unknown key '" + word + "' (expected KEY SECONDS or screenshot FILE.png)");
        const bool hold = Controller::is_hold_key(sl.key);
        sl.kind = hold ? ScriptLine::Kind::Hold : ScriptLine::Kind::Press;
        if (rest.empty()) {
            if (hold) fail("'" + sl.key + "' needs a duration in seconds");
        } else {
            double v = 0;
            auto [end, ec] = std::from_chars(rest.data(), rest.data() + rest.size(), v);
            if (ec != std::errc() || end != rest.data() + rest.size())
                fail("'" + rest + "' is not a number of seconds");
            if (!std::isfinite(v) || v < 0.0 || v > kMaxSeconds)
                fail("seconds must be in [0, " + std::to_string(static_cast<int>(kMaxSeconds)) + "]");
            sl.seconds = v;
        }
        out.push_back(sl);
    }
    return out;
}

std::vector<ScriptLine> load_script(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw ScriptError("--script: cannot read '" + path + "'");
    std::ostringstream ss;
    ss << f.rdbuf();
    if (f.bad()) throw ScriptError("--script: cannot read '" + path + "'");
    return parse_script(ss.str(), path);
}

void run_script(const std::vector<ScriptLine>& lines, Controller& controller, float dt,
                const ScriptHooks& hooks) {
    for (const ScriptLine& l : lines) {
        switch (l.kind) {
            case ScriptLine::Kind::Hold: {
                const std::vector<std::string> held{l.key};
                // Whole frames, then the remainder, so the total is the line's time.
                const long long frames = static_cast<long long>(std::floor(l.seconds / dt));
                for (long long i = 0; i < frames; ++i) {
                    controller.step(held, dt);
                    if (hooks.frame && !hooks.frame()) return;
                }
                const float rest = static_cast<float>(l.seconds - static_cast<double>(frames) * dt);
                if (rest > 1e-6f) {
                    controller.step(held, rest);
                    if (hooks.frame && !hooks.frame()) return;
                }
                break;
            }
            case ScriptLine::Kind::Press: {
                Action a = controller.press(l.key);
                if (a == Action::Quit) return;
                if (a == Action::Renderer && hooks.renderer) hooks.renderer();
                if (a == Action::Screenshot && hooks.screenshot) {
                    ScriptLine shot = l;
                    shot.kind = ScriptLine::Kind::Screenshot;
                    shot.file.clear();
                    hooks.screenshot(shot);
                }
                if (hooks.frame && !hooks.frame()) return;
                break;
            }
            case ScriptLine::Kind::Screenshot:
                if (hooks.screenshot) hooks.screenshot(l);
                break;
        }
        if (hooks.line_done) hooks.line_done(l);
    }
}

}  // namespace raster::viewer
