#pragma once
// A deliberately small, strict XML reader for the report tests: it checks well-formedness (balanced and
// matching tags, quoted and unique attributes, known entities, nothing stray outside the root) and gives
// the element tree back, so that tests can look at what the SVG and HTML writers produced. In HTML mode it
// also accepts a DOCTYPE, HTML's void elements (<meta>, <br>, ...) and raw text in <style>.
#include <cctype>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace m2r::test {

struct XmlNode {
  std::string name;
  std::map<std::string, std::string> attrs;  ///< entity references resolved
  std::vector<std::unique_ptr<XmlNode>> children;
  std::string text;  ///< concatenated character data directly inside (entities resolved)

  bool has(const std::string& a) const { return attrs.count(a) > 0; }
  std::string attr(const std::string& a) const {
    auto it = attrs.find(a);
    return it == attrs.end() ? std::string() : it->second;
  }
  /// All text inside, including that of descendants (e.g. tspans).
  std::string allText() const {
    std::string s = text;
    for (const auto& c : children) s += c->allText();
    return s;
  }
  bool hasClass(const std::string& c) const {
    std::istringstream in(attr("class"));
    std::string w;
    while (in >> w)
      if (w == c) return true;
    return false;
  }
  /// Every descendant (depth first, document order) named `n` ("" = any).
  void collect(const std::string& n, std::vector<const XmlNode*>& out) const {
    for (const auto& c : children) {
      if (n.empty() || c->name == n) out.push_back(c.get());
      c->collect(n, out);
    }
  }
  std::vector<const XmlNode*> all(const std::string& n = {}) const {
    std::vector<const XmlNode*> out;
    collect(n, out);
    return out;
  }
  std::vector<const XmlNode*> withClass(const std::string& n, const std::string& cls) const {
    std::vector<const XmlNode*> out;
    for (const XmlNode* e : all(n))
      if (e->hasClass(cls)) out.push_back(e);
    return out;
  }
};

class XmlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class XmlReader {
 public:
  explicit XmlReader(std::string text, bool html = false) : s_(std::move(text)), html_(html) {}

  /// Parses the whole document; throws XmlError("offset N: ...") when it is not well-formed.
  std::unique_ptr<XmlNode> parse() {
    skipProlog();
    if (!at("<")) fail("expected the root element");
    auto root = element();
    skipMisc();
    if (i_ != s_.size()) fail("content after the root element");
    return root;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw XmlError("offset " + std::to_string(i_) + ": " + what + " near '" + s_.substr(i_, 40) + "'");
  }
  bool at(const char* p) const { return s_.compare(i_, std::char_traits<char>::length(p), p) == 0; }
  void skipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void skipUntil(const char* end) {
    const size_t k = s_.find(end, i_);
    if (k == std::string::npos) fail(std::string("unterminated construct, expected '") + end + "'");
    i_ = k + std::char_traits<char>::length(end);
  }
  // XML 1.0 [15]: a comment may not contain "--" nor end in "-" ("--->").
  void comment() {
    i_ += 4;
    const size_t dd = s_.find("--", i_);
    if (dd == std::string::npos) fail("unterminated comment");
    if (s_.compare(dd, 3, "-->") != 0 || (dd > i_ && s_[dd - 1] == '-')) {
      i_ = dd;
      fail("'--' inside a comment");
    }
    i_ = dd + 3;
  }
  void skipMisc() {
    for (;;) {
      skipSpace();
      if (at("<!--")) comment();
      else if (at("<?")) skipUntil("?>");
      else return;
    }
  }
  void skipProlog() {
    skipMisc();
    if (at("<!DOCTYPE") || at("<!doctype")) {
      if (!html_) fail("DOCTYPE not expected in SVG");
      skipUntil(">");
    }
    skipMisc();
  }
  static bool nameChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.'; }
  std::string name() {
    const size_t b = i_;
    while (i_ < s_.size() && nameChar(s_[i_])) ++i_;
    if (i_ == b) fail("expected a name");
    return s_.substr(b, i_ - b);
  }
  std::string decode(const std::string& raw) {
    std::string out;
    for (size_t k = 0; k < raw.size(); ++k) {
      const char c = raw[k];
      if (c == '<') fail("raw '<' in text or attribute");
      if (c != '&') {
        out += c;
        continue;
      }
      const size_t semi = raw.find(';', k);
      if (semi == std::string::npos) fail("unterminated entity reference");
      const std::string ent = raw.substr(k + 1, semi - k - 1);
      if (ent == "amp") out += '&';
      else if (ent == "lt") out += '<';
      else if (ent == "gt") out += '>';
      else if (ent == "quot") out += '"';
      else if (ent == "apos") out += '\'';
      else if (ent.size() > 1 && ent[0] == '#') {
        const bool hex = ent[1] == 'x';
        const std::string digits = ent.substr(hex ? 2 : 1);
        if (digits.empty() || digits.find_first_not_of(hex ? "0123456789abcdefABCDEF" : "0123456789") != std::string::npos)
          fail("bad character reference &" + ent + ";");
        const unsigned long cp = std::stoul(digits, nullptr, hex ? 16 : 10);
        if (cp == 0 || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) fail("character reference &" + ent + "; is no character");
        if (cp < 0x80) {  // UTF-8 encoding of the referenced character
          out += static_cast<char>(cp);
        } else if (cp < 0x800) {
          out += static_cast<char>(0xC0 | (cp >> 6));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else if (cp < 0x10000) {
          out += static_cast<char>(0xE0 | (cp >> 12));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        } else {
          out += static_cast<char>(0xF0 | (cp >> 18));
          out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
          out += static_cast<char>(0x80 | (cp & 0x3F));
        }
      } else {
        fail("unknown entity &" + ent + ";");
      }
      k = semi;
    }
    return out;
  }
  bool isVoid(const std::string& n) const {
    if (!html_) return false;
    for (const char* v : {"meta", "br", "hr", "img", "input", "link", "area", "base", "col", "embed", "source", "wbr"})
      if (n == v) return true;
    return false;
  }
  std::unique_ptr<XmlNode> element() {
    ++i_;  // '<'
    auto node = std::make_unique<XmlNode>();
    node->name = name();
    for (;;) {
      const size_t before = i_;
      skipSpace();
      if (at("/>")) {
        i_ += 2;
        return node;
      }
      if (at(">")) {
        ++i_;
        break;
      }
      if (i_ == before) fail("expected whitespace before an attribute");
      const std::string a = name();
      skipSpace();
      if (!at("=")) fail("attribute '" + a + "' without a value");
      ++i_;
      skipSpace();
      if (i_ >= s_.size() || (s_[i_] != '"' && s_[i_] != '\'')) fail("attribute '" + a + "' value not quoted");
      const char q = s_[i_++];
      const size_t end = s_.find(q, i_);
      if (end == std::string::npos) fail("unterminated attribute value");
      if (node->attrs.count(a)) fail("duplicate attribute '" + a + "'");
      node->attrs[a] = decode(s_.substr(i_, end - i_));
      i_ = end + 1;
    }
    if (isVoid(node->name)) return node;
    if (html_ && (node->name == "style" || node->name == "script")) {
      const std::string close = "</" + node->name + ">";
      const size_t end = s_.find(close, i_);
      if (end == std::string::npos) fail("unterminated <" + node->name + ">");
      node->text = s_.substr(i_, end - i_);
      i_ = end + close.size();
      return node;
    }
    for (;;) {
      if (i_ >= s_.size()) fail("unterminated element <" + node->name + ">");
      if (at("</")) {
        i_ += 2;
        const std::string n = name();
        if (n != node->name) fail("closing </" + n + "> does not match <" + node->name + ">");
        skipSpace();
        if (!at(">")) fail("expected '>'");
        ++i_;
        return node;
      }
      if (at("<!--")) {
        comment();
        continue;
      }
      if (at("<")) {
        node->children.push_back(element());
        continue;
      }
      const size_t end = s_.find('<', i_);
      if (end == std::string::npos) fail("unterminated element <" + node->name + ">");
      node->text += decode(s_.substr(i_, end - i_));
      i_ = end;
    }
  }

  std::string s_;
  size_t i_ = 0;
  bool html_;
};

inline std::unique_ptr<XmlNode> parseXml(const std::string& text, bool html = false) { return XmlReader(text, html).parse(); }

/// "x,y x,y ..." of a polygon/polyline.
inline std::vector<Eigen::Vector2d> parsePoints(const std::string& s) {
  std::vector<Eigen::Vector2d> pts;
  std::istringstream in(s);
  std::string pair;
  while (in >> pair) {
    const size_t comma = pair.find(',');
    if (comma == std::string::npos) throw XmlError("point without a comma: '" + pair + "'");
    pts.emplace_back(std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)));
  }
  return pts;
}

/// The four numbers of a viewBox attribute.
inline Eigen::Vector4d parseViewBox(const std::string& s) {
  std::istringstream in(s);
  Eigen::Vector4d v;
  if (!(in >> v[0] >> v[1] >> v[2] >> v[3])) throw XmlError("bad viewBox '" + s + "'");
  return v;
}

}  // namespace m2r::test
