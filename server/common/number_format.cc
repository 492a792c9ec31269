#include "common/number_format.h"

#include <dragonbox/dragonbox.h>

#include <charconv>
#include <cstdint>
#include <cstring>

namespace parasim {

namespace {

// Two-digit exponents.
constexpr char kPairs[] =
    "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
    "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
    "8081828384858687888990919293949596979899";

// The decimal digits of v > 0, without a loop: from its bit length (log10(2) ~ 1233 / 4096).
int DigitCount(std::uint64_t v) {
  static constexpr std::uint64_t kPowers[] = {1,
                                              10,
                                              100,
                                              1000,
                                              10000,
                                              100000,
                                              1000000,
                                              10000000,
                                              100000000,
                                              1000000000,
                                              10000000000,
                                              100000000000,
                                              1000000000000,
                                              10000000000000,
                                              100000000000000,
                                              1000000000000000,
                                              10000000000000000,
                                              100000000000000000,
                                              1000000000000000000,
                                              10000000000000000000u};
  const int t = ((64 - __builtin_clzll(v)) * 1233) >> 12;
  return t + 1 - (v < kPowers[t]);
}

// v < 1e8 as eight ASCII digits in one word, the first digit in its lowest byte (the first in
// memory on this little-endian target), computed in all lanes at once: 4-digit halves in the
// two 32-bit lanes, then 2-digit quarters in 16-bit lanes, then digits in bytes. The divisions
// are multiplications: x / 100 = (x * 5243) >> 19 for x < 43699, x / 10 = (x * 103) >> 10 for
// x < 179; the masks drop what a lane's product shifted into the lane below.
[[gnu::always_inline]] inline std::uint64_t EightDigits(std::uint32_t v) {
  const std::uint64_t halves = (v / 10000) | (static_cast<std::uint64_t>(v % 10000) << 32);
  const std::uint64_t hundreds = ((halves * 5243) >> 19) & 0x0000007f0000007fULL;
  const std::uint64_t quarters = hundreds | ((halves - hundreds * 100) << 16);
  const std::uint64_t tens = ((quarters * 103) >> 10) & 0x000f000f000f000fULL;
  const std::uint64_t digits = tens | ((quarters - tens * 10) << 8);
  return digits + 0x3030303030303030ULL;
}

void Store8(char* out, std::uint64_t word) { std::memcpy(out, &word, 8); }

// v < 1e17 (a double's shortest significand), of n digits, at out[0, n); out[n, 16) may be
// written too. Whole words, never read back. Returns the first eight digits as a word (fewer
// if n < 8, then zero bytes), for the caller to place without reading them back from memory.
[[gnu::always_inline]] inline std::uint64_t WriteDigits(char* out, std::uint64_t v, int n) {
  if (n <= 8) {  // the last n of eight digits
    const std::uint64_t word = EightDigits(static_cast<std::uint32_t>(v)) >> (8 * (8 - n));
    Store8(out, word);
    return word;
  }
  const std::uint64_t low = EightDigits(static_cast<std::uint32_t>(v % 100000000));
  std::uint64_t high = v / 100000000;  // n - 8 digits
  if (n == 17) {
    const std::uint64_t first = '0' + high / 100000000;
    const std::uint64_t next = EightDigits(static_cast<std::uint32_t>(high % 100000000));
    out[0] = static_cast<char>(first);
    Store8(out + 1, next);
    Store8(out + 9, low);
    return first | (next << 8);
  }
  const std::uint64_t word = EightDigits(static_cast<std::uint32_t>(high)) >> (8 * (16 - n));
  Store8(out, word);
  Store8(out + n - 8, low);
  return n == 16 ? word : word | (low << (8 * (n - 8)));
}

}  // namespace

char* FormatShortest(char* out, double value) {
  std::uint64_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  if ((bits << 1) == 0) {  // +-0: Dragonbox takes nonzero finite numbers only
    if (negative) *out++ = '-';
    *out++ = '0';
    return out;
  }
  if (((bits >> 52) & 0x7ff) == 0x7ff) {  // infinity, NaN
    return std::to_chars(out, out + kShortestDoubleMaxChars, value).ptr;
  }
  char* const start = out;
  // value = +-significand * 10^exponent with the fewest digits that read back as value, and
  // of those the nearest to it (ties to even): what Ryu, and so std::to_chars, gives.
  const auto decimal = jkj::dragonbox::to_decimal(value, jkj::dragonbox::policy::sign::ignore);
  if (negative) *out++ = '-';
  const int n = DigitCount(decimal.significand);
  const int e = decimal.exponent;
  // std::to_chars' choice: fixed if it is not longer than scientific (d.ddde+XX, at least two
  // exponent digits).
  const int sci_exponent = e + n - 1;
  const int sci_length = n + (n > 1) + 2 + (sci_exponent >= 100 || sci_exponent <= -100 ? 3 : 2);
  const int integer_digits = n + e;  // in fixed notation
  const int fixed_length = e >= 0 ? integer_digits : (integer_digits > 0 ? n + 1 : 2 - e);
  // The digits go where they stay, written once by small stores (a copy that read them back
  // at once would wait for those stores: a failed store-to-load forwarding).
  if (fixed_length <= sci_length) {
    if (e >= 0) {  // an integer: the digits and e <= 5 zeros
      // Fixed notation prints the double's exact integer, which from 2^53 on can differ from
      // the shortest digits padded with zeros; below 2^53 the integer is the only one that
      // reads back as the value, so both agree. Rare (at most 22 digits): the library does it.
      if (value >= 0x1p53 || value <= -0x1p53) {
        return std::to_chars(start, start + kShortestDoubleMaxChars, value).ptr;
      }
      WriteDigits(out, decimal.significand, n);
      std::memcpy(out + n, "00000000", 8);
      return out + integer_digits;
    }
    if (integer_digits > 0) {  // ddd.ddd
      // The digits one place right, then the first word again with the point inserted.
      const std::uint64_t first = WriteDigits(out + 1, decimal.significand, n);
      if (integer_digits < 8) {
        const std::uint64_t integer_mask = (std::uint64_t{1} << (8 * integer_digits)) - 1;
        Store8(out, (first & integer_mask) | (std::uint64_t{'.'} << (8 * integer_digits)) |
                        ((first & ~integer_mask) << 8));
      } else {  // 1e7 and above with a fraction: rare; the integer part moves one left
        for (int i = 0; i < integer_digits; ++i) out[i] = out[i + 1];
        out[integer_digits] = '.';
      }
      return out + n + 1;
    }
    // 0.000ddd, with at most 3 zeros after the point (more and scientific is shorter).
    std::memcpy(out, "0.000000", 8);
    WriteDigits(out + 2 - integer_digits, decimal.significand, n);
    return out + 2 - e;
  }
  // d.ddde+XX
  out[0] = static_cast<char>(WriteDigits(out + 1, decimal.significand, n));
  char* p = out + 1;
  if (n > 1) {
    *p = '.';
    p += n;
  }
  *p++ = 'e';
  int x = sci_exponent;
  if (x < 0) {
    *p++ = '-';
    x = -x;
  } else {
    *p++ = '+';
  }
  if (x >= 100) {
    *p++ = static_cast<char>('0' + x / 100);
    x %= 100;
  }
  std::memcpy(p, kPairs + 2 * x, 2);
  return p + 2;
}

}  // namespace parasim
