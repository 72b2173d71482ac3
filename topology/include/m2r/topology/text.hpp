#pragma once
// Text in and out of m2r: the one number parser, the one number formatter, the one XML escaper and the
// check every user-given name passes (docs/assembly-format.md, "Names").
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace m2r {

/// Parses all of `text` (leading and trailing blanks allowed) as a decimal or hexadecimal floating-point
/// number. Subnormal values and values that underflow to zero are numbers; overflow, "inf", "nan" and
/// trailing characters are not. Returns nullopt for anything but a finite number.
std::optional<double> parseNumber(std::string_view text);

/// Passed as `decimals` to formatNumber: the shortest text that reads back as the same double.
inline constexpr int kRoundTrip = -1;

/// `v` as text for files m2r writes. With `decimals` >= 0 (at most 12): fixed-point with at most that many
/// decimals, trailing zeros and a trailing point removed. With kRoundTrip: the shortest text that parses
/// back to exactly `v`. "-0" prints as "0"; non-finite values print as "nan", "inf", "-inf".
std::string formatNumber(double v, int decimals = kRoundTrip);

/// `v` in scientific notation with `digits` (0 to 17) digits after the point, as C's "%.*e" writes it
/// ("1.50e+06", "-3e-05"); "-0" prints as "0e+00" (with the digits); non-finite values as formatNumber.
std::string formatScientific(double v, int digits);

/// Escapes text for XML/HTML character data and attribute values: & < > " ' become entities, and any byte
/// sequence XML 1.0 cannot carry (invalid UTF-8, control characters other than tab and newline, U+FFFE,
/// U+FFFF) becomes U+FFFD, so the result is well-formed inside any element or quoted attribute.
std::string xmlEscape(std::string_view text);

/// Text for the inside of an XML comment <!-- ... -->: escaped as xmlEscape does, and every "--" (which a
/// comment may not contain, nor end in "-") broken up with a space.
std::string xmlCommentText(std::string_view text);

/// Why `text` is not an acceptable name or id, or nullopt if it is: a name is non-empty, valid UTF-8, and
/// holds no control characters (U+0000-U+001F, U+007F-U+009F) and neither U+FFFE nor U+FFFF.
std::optional<std::string> nameProblem(std::string_view text);

/// `text` made printable for a message: invalid UTF-8 bytes and control characters shown as \xNN.
std::string printable(std::string_view text);

/// Longest text messageValue() shows of a value, in bytes (before the note of its full size).
inline constexpr std::size_t kMessageValueBytes = 60;

/// A user's value (a field, a flag's text, a path) for an error message: printable(), and cut after
/// kMessageValueBytes bytes (at a character boundary) with "…(N bytes)" giving the full size, so that a
/// 5 MB field makes a short message. Every value a message echoes goes through here (numbers through
/// formatNumber()).
std::string messageValue(std::string_view text);

}  // namespace m2r
