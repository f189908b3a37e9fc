// The glTF loader's error (without the file name: the caller prefixes it)
// and the escaping every message goes through before it reaches a user.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace raster::gltf {

struct Problem {
    std::string message;
};
[[noreturn]] inline void fail(const std::string& message) { throw Problem{message}; }

// The length of the valid UTF-8 sequence at text[at] (a printable character
// or not), or 0 if the bytes there are not one (overlong forms, surrogates,
// code points past U+10FFFF and stray continuation bytes are not).
inline size_t utf8_sequence_length(std::string_view text, size_t at) {
    const auto byte = [&](size_t i) { return static_cast<uint8_t>(text[i]); };
    const uint8_t lead = byte(at);
    if (lead < 0x80) return 1;
    size_t length = lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : lead >= 0xC2 ? 2 : 0;
    if (length == 0 || lead > 0xF4 || at + length > text.size()) return 0;
    for (size_t i = 1; i < length; ++i)
        if ((byte(at + i) & 0xC0) != 0x80) return 0;
    const uint8_t second = byte(at + 1);
    if (lead == 0xE0 && second < 0xA0) return 0;  // overlong
    if (lead == 0xED && second >= 0xA0) return 0;  // UTF-16 surrogate
    if (lead == 0xF0 && second < 0x90) return 0;  // overlong
    if (lead == 0xF4 && second >= 0x90) return 0;  // past U+10FFFF
    return length;
}

// `text` safe to print on a terminal: every control character (C0, DEL, C1)
// and every byte that is not part of valid UTF-8 becomes \xNN; printable
// UTF-8 (a non-ASCII file name, say) is kept. Used on every message that
// can quote file content (URIs, JSON keys, parser messages).
inline std::string printable(std::string_view text) {
    static const char* hex = "0123456789ABCDEF";
    std::string out;
    out.reserve(text.size());
    auto escape = [&](uint8_t b) {
        out += "\\x";
        out += hex[b >> 4];
        out += hex[b & 15];
    };
    for (size_t at = 0; at < text.size();) {
        const uint8_t b = static_cast<uint8_t>(text[at]);
        const size_t length = utf8_sequence_length(text, at);
        const bool c1_control = b == 0xC2 && length == 2 && static_cast<uint8_t>(text[at + 1]) < 0xA0;
        if (length == 0 || b < 0x20 || b == 0x7F || c1_control) {
            escape(b);
            ++at;
        } else {
            out.append(text.substr(at, length));
            at += length;
        }
    }
    return out;
}

}  // namespace raster::gltf
