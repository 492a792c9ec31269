// Text of doubles for the time histories: the shortest form that reads back as the same double.
#pragma once

#include <cstddef>

namespace parasim {

/// The longest text FormatShortest makes: "-2.2250738585072014e-308".
inline constexpr std::size_t kShortestDoubleMaxChars = 24;
/// The bytes from `out` that FormatShortest may write: the number and scratch after it (blocks
/// of digits and zeros are written whole, which is part of what makes it fast).
inline constexpr std::size_t kShortestDoubleRoom = 32;

/// Writes `value` at `out` as the shortest decimal text that parses back (strtod,
/// std::from_chars) to the identical double, and returns the end of the text. The text is the
/// same, byte for byte, as std::to_chars(first, last, value) without a format (fixed or
/// scientific, whichever is shorter, fixed on a tie; "-0", "inf", "-nan", ...), at about half
/// its cost: the shortest digits come from the Dragonbox algorithm. `out` must have
/// kShortestDoubleRoom writable bytes; the bytes after the returned end are unspecified.
char* FormatShortest(char* out, double value);

}  // namespace parasim
