#include "m2r/topology/text.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <string>

namespace m2r {

namespace {

constexpr char32_t kInvalid = 0xFFFFFFFF;

// Decodes one UTF-8 code point at s[i], advancing i; kInvalid (advancing one byte) for an ill-formed
// sequence: a stray continuation byte, a truncated sequence, an overlong form, a surrogate, > U+10FFFF.
char32_t decode(std::string_view s, size_t& i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  int len = 0;
  char32_t cp = 0;
  if (b0 < 0x80) {
    ++i;
    return b0;
  } else if ((b0 & 0xE0) == 0xC0) {
    len = 2, cp = b0 & 0x1F;
  } else if ((b0 & 0xF0) == 0xE0) {
    len = 3, cp = b0 & 0x0F;
  } else if ((b0 & 0xF8) == 0xF0) {
    len = 4, cp = b0 & 0x07;
  } else {
    ++i;
    return kInvalid;
  }
  if (i + static_cast<size_t>(len) > s.size()) {
    ++i;
    return kInvalid;
  }
  for (int k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(s[i + static_cast<size_t>(k)]);
    if ((b & 0xC0) != 0x80) {
      ++i;
      return kInvalid;
    }
    cp = (cp << 6) | (b & 0x3F);
  }
  static constexpr char32_t kMin[5] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMin[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) {
    ++i;
    return kInvalid;
  }
  i += static_cast<size_t>(len);
  return cp;
}

bool isControl(char32_t cp) { return cp < 0x20 || (cp >= 0x7F && cp <= 0x9F); }

// Characters XML 1.0 allows (production [2] Char), of those decode() can return.
bool xmlAllowed(char32_t cp) {
  if (cp == kInvalid) return false;
  if (cp < 0x20) return cp == 0x09 || cp == 0x0A || cp == 0x0D;
  return cp != 0xFFFE && cp != 0xFFFF;
}

constexpr const char* kReplacement = "\xEF\xBF\xBD";  // U+FFFD

}  // namespace

std::optional<double> parseNumber(std::string_view text) {
  size_t b = 0, e = text.size();
  while (b < e && (text[b] == ' ' || text[b] == '\t')) ++b;
  while (e > b && (text[e - 1] == ' ' || text[e - 1] == '\t' || text[e - 1] == '\r')) --e;
  if (b == e) return std::nullopt;
  const std::string t(text.substr(b, e - b));
  // strtod, unlike std::stod, returns subnormal and underflowing values instead of throwing.
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || t[0] == ' ' || t[0] == '\t' || t[0] == '\n') return std::nullopt;
  if (!std::isfinite(v)) return std::nullopt;
  return v;
}

std::string formatNumber(double v, int decimals) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (v == 0) return "0";
  char buf[64];
  if (decimals < 0) {
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
  decimals = decimals > 12 ? 12 : decimals;
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s = buf;
  if (s.size() >= sizeof buf - 1) {  // |v| too large for fixed point in the buffer: shortest form instead
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
  }
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

std::string xmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  size_t i = 0;
  while (i < text.size()) {
    const size_t start = i;
    const char32_t cp = decode(text, i);
    if (!xmlAllowed(cp)) {
      out += kReplacement;
      continue;
    }
    switch (cp) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out.append(text.substr(start, i - start));
    }
  }
  return out;
}

std::string xmlCommentText(std::string_view text) {
  std::string out;
  for (char c : xmlEscape(text)) {
    if (c == '-' && !out.empty() && out.back() == '-') out += ' ';
    out += c;
  }
  if (!out.empty() && out.back() == '-') out += ' ';
  return out;
}

std::optional<std::string> nameProblem(std::string_view text) {
  if (text.empty()) return "it is empty";
  size_t i = 0;
  while (i < text.size()) {
    const size_t at = i;
    const char32_t cp = decode(text, i);
    char buf[96];
    if (cp == kInvalid) {
      std::snprintf(buf, sizeof buf, "byte 0x%02X at offset %zu is not valid UTF-8", static_cast<unsigned char>(text[at]), at);
      return std::string(buf);
    }
    if (isControl(cp) || cp == 0xFFFE || cp == 0xFFFF) {
      std::snprintf(buf, sizeof buf, "it contains the control character U+%04X at offset %zu",
                    static_cast<unsigned>(cp), at);
      return std::string(buf);
    }
  }
  return std::nullopt;
}

std::string printable(std::string_view text) {
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    const size_t start = i;
    const char32_t cp = decode(text, i);
    if (cp == kInvalid || isControl(cp) || cp == 0xFFFE || cp == 0xFFFF) {
      for (size_t k = start; k < i; ++k) {
        char buf[8];
        std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(text[k]));
        out += buf;
      }
    } else {
      out.append(text.substr(start, i - start));
    }
  }
  return out;
}

std::string formatScientific(double v, int digits) {
  if (!std::isfinite(v)) return formatNumber(v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*e", std::clamp(digits, 0, 17), v + 0.0);  // + 0.0: no -0
  return buf;
}

std::string messageValue(std::string_view text) {
  if (text.size() <= kMessageValueBytes) return printable(text);
  size_t cut = kMessageValueBytes;  // back to the start of a UTF-8 character
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return printable(text.substr(0, cut)) + "\u2026(" + std::to_string(text.size()) + " bytes)";
}

}  // namespace m2r
