// Amplitude spectra and the index of similarity (Guglieri 2012; MODEL.md, "Results").
#include "analysis/spectrum.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <istream>
#include <ostream>
#include <sstream>
#include <string_view>
#include <utility>

#include "common/error.h"
#include "common/text_file.h"

namespace parasim::analysis {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMinGridPoints = 8;

using Complex = std::complex<double>;

bool IsPowerOfTwo(std::size_t n) { return n > 0 && (n & (n - 1)) == 0; }

// In-place iterative radix-2 FFT (Cooley-Tukey, decimation in time); n a power of two. Twiddles
// from their exact angle rather than a recurrence, so the error does not grow with n.
void Radix2(std::vector<Complex>* data, bool inverse) {
  std::vector<Complex>& a = *data;
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {  // bit-reversal permutation
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  const double sign = inverse ? 1.0 : -1.0;
  std::vector<Complex> twiddle;
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2;
    twiddle.resize(half);
    for (std::size_t k = 0; k < half; ++k) {
      twiddle[k] =
          std::polar(1.0, sign * 2.0 * kPi * static_cast<double>(k) / static_cast<double>(len));
    }
    for (std::size_t start = 0; start < n; start += len) {
      for (std::size_t k = 0; k < half; ++k) {
        const Complex t = twiddle[k] * a[start + k + half];
        a[start + k + half] = a[start + k] - t;
        a[start + k] += t;
      }
    }
  }
}

// Bluestein: X_k = c_k sum_n (x_n c_n) conj(c_{k-n}), c_k = exp(-i pi k^2 / n), a convolution
// done with radix-2 transforms of length m >= 2n - 1. k^2 is reduced mod 2n in integers so that
// the chirp's angle stays exact for large k.
std::vector<Complex> Bluestein(const std::vector<Complex>& x) {
  const std::size_t n = x.size();
  std::size_t m = 1;
  while (m < 2 * n - 1) m <<= 1;
  std::vector<Complex> chirp(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint64_t k2 =
        (static_cast<std::uint64_t>(k) * k) % (2 * static_cast<std::uint64_t>(n));
    chirp[k] = std::polar(1.0, -kPi * static_cast<double>(k2) / static_cast<double>(n));
  }
  std::vector<Complex> a(m, 0.0), b(m, 0.0);
  for (std::size_t k = 0; k < n; ++k) a[k] = x[k] * chirp[k];
  b[0] = std::conj(chirp[0]);
  for (std::size_t k = 1; k < n; ++k) b[k] = b[m - k] = std::conj(chirp[k]);
  Radix2(&a, false);
  Radix2(&b, false);
  for (std::size_t k = 0; k < m; ++k) a[k] *= b[k];
  Radix2(&a, true);
  std::vector<Complex> out(n);
  const double scale = 1.0 / static_cast<double>(m);
  for (std::size_t k = 0; k < n; ++k) out[k] = chirp[k] * a[k] * scale;
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> SplitFields(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    fields.push_back(
        Trim(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::string Where(const std::string& source, std::size_t line, std::size_t column = 0) {
  std::string out = source + ":" + std::to_string(line);
  if (column > 0) out += ":" + std::to_string(column);
  return out;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

std::string Number(double value) {
  char buffer[32];
  const auto result =
      std::to_chars(buffer, buffer + sizeof buffer, value, std::chars_format::general, 9);
  return std::string(buffer, result.ptr);
}

double ParseNumber(std::string_view field, const std::string& where, const std::string& name) {
  double value = 0;
  const auto result = std::from_chars(field.data(), field.data() + field.size(), value);
  if (field.empty() || result.ec != std::errc() || result.ptr != field.data() + field.size()) {
    throw InputError(where + ": " + name + ": expected a number, got '" + std::string(field) + "'");
  }
  if (!std::isfinite(value)) {
    throw InputError(where + ": " + name + ": expected a finite number, got '" +
                     std::string(field) + "'");
  }
  return value;
}

// The samples [i0, i1] of s that cover [from, to]: t[i0] <= from, t[i1] >= to, i0 < i1.
std::pair<std::size_t, std::size_t> Cover(const Signal& s, double from_s, double to_s) {
  const auto& t = s.time_s;
  const std::size_t first =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), from_s) - t.begin());
  const std::size_t i0 = first > 0 ? first - 1 : 0;
  std::size_t i1 = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), to_s) - t.begin());
  i1 = std::min(std::max(i1, i0 + 1), t.size() - 1);
  return {i0, i1};
}

// The median interval between the samples of s that cover [from, to].
double MedianInterval(const Signal& s, double from_s, double to_s) {
  const auto [i0, i1] = Cover(s, from_s, to_s);
  const auto& t = s.time_s;
  std::vector<double> intervals;
  intervals.reserve(i1 - i0);
  for (std::size_t i = i0; i < i1; ++i) intervals.push_back(t[i + 1] - t[i]);
  std::nth_element(intervals.begin(), intervals.begin() + intervals.size() / 2, intervals.end());
  return intervals[intervals.size() / 2];
}

// True if every sample covering [from, to] has the same value (then so has the resampled window,
// up to rounding, which would otherwise leave a spectrum of rounding noise).
bool IsConstantOver(const Signal& s, double from_s, double to_s) {
  const auto [i0, i1] = Cover(s, from_s, to_s);
  return std::all_of(s.value.begin() + static_cast<std::ptrdiff_t>(i0),
                     s.value.begin() + static_cast<std::ptrdiff_t>(i1) + 1,
                     [&](double v) { return v == s.value[i0]; });
}

void CheckWindow(const Signal& s, double from_s, double to_s) {
  if (from_s < s.time_s.front() || to_s > s.time_s.back()) {
    throw InputError(s.source + ": window [" + Number(from_s) + ", " + Number(to_s) +
                     "] s is outside the data: " + s.column + " has time_s from " +
                     Number(s.time_s.front()) + " to " + Number(s.time_s.back()) + " s");
  }
}

}  // namespace

// --- transforms --------------------------------------------------------------------------------

std::vector<Complex> Dft(const std::vector<Complex>& x) {
  if (x.size() <= 1) return x;
  if (IsPowerOfTwo(x.size())) {
    std::vector<Complex> a = x;
    Radix2(&a, false);
    return a;
  }
  return Bluestein(x);
}

AmplitudeSpectrum ComputeAmplitudeSpectrum(const std::vector<double>& samples, double dt_s,
                                           Window window) {
  const std::size_t n = samples.size();
  if (n < 2 || !(dt_s > 0)) {
    throw InputError("amplitude spectrum: need at least 2 samples and dt > 0, got " +
                     std::to_string(n) + " samples, dt = " + Number(dt_s) + " s");
  }
  double mean = 0;
  for (double v : samples) mean += v;
  mean /= static_cast<double>(n);
  std::vector<Complex> x(n);
  double gain = 0;  // coherent gain sum w_j: a sine of amplitude a on a line gives |X| = a gain / 2
  for (std::size_t j = 0; j < n; ++j) {
    // Periodic ("DFT-even") Hann: exactly a/2, a, a/2 on and beside a sine's line.
    const double w =
        window == Window::kHann
            ? 0.5 * (1.0 - std::cos(2.0 * kPi * static_cast<double>(j) / static_cast<double>(n)))
            : 1.0;
    x[j] = (samples[j] - mean) * w;
    gain += w;
  }
  const std::vector<Complex> spectrum = Dft(x);
  AmplitudeSpectrum out;
  const std::size_t lines = n / 2;
  out.omega_rad_s.resize(lines);
  out.amplitude.resize(lines);
  const double d_omega = 2.0 * kPi / (static_cast<double>(n) * dt_s);
  for (std::size_t k = 1; k <= lines; ++k) {
    const double sides = 2 * k == n ? 1.0 : 2.0;  // the Nyquist line has no mirror image
    out.omega_rad_s[k - 1] = static_cast<double>(k) * d_omega;
    out.amplitude[k - 1] = sides * std::abs(spectrum[k]) / gain;
  }
  return out;
}

SpectralIndices ComputeIndices(const AmplitudeSpectrum& spectrum,
                               std::optional<double> max_omega_rad_s) {
  SpectralIndices r;
  for (std::size_t i = 0; i < spectrum.amplitude.size(); ++i) {
    const double a = spectrum.amplitude[i], w = spectrum.omega_rad_s[i];
    if (max_omega_rad_s && w > *max_omega_rad_s) break;  // lines are in increasing frequency
    ++r.lines;
    r.s0 += a;
    r.s1 += a * w;
    r.s2 += a * w * w;
  }
  if (r.lines == 0) {
    throw InputError(
        "no spectral line at or below " + Number(max_omega_rad_s.value_or(0)) +
        " rad/s (the lowest is at " +
        (spectrum.omega_rad_s.empty() ? std::string("-") : Number(spectrum.omega_rad_s.front())) +
        " rad/s: a longer window or a higher band limit)");
  }
  if (!(r.s0 > 0)) {
    throw InputError("every spectral amplitude is zero (a constant signal): no indices");
  }
  r.eta1 = r.s0 / static_cast<double>(r.lines);
  r.eta2_rad_s = r.s1 / r.s0;
  r.eta3_rad_s = std::sqrt(r.s2 / r.s0);
  return r;
}

Similarity CompareIndices(const SpectralIndices& a, const SpectralIndices& b) {
  return {a.eta1 / b.eta1, a.eta2_rad_s / b.eta2_rad_s, a.eta3_rad_s / b.eta3_rad_s};
}

// --- files ---------------------------------------------------------------------------------------

std::optional<std::size_t> FindSignalColumn(const std::vector<std::string>& header,
                                            const std::string& signal, const std::string& where) {
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (header[i] == signal) return i;
  }
  // parasim's unit suffixes (server/physics/README.md: units in the names).
  static const char* const kUnits[] = {"s", "m",  "m_s",   "m_s2", "deg", "deg_s", "rad", "rad_s",
                                       "g", "kg", "kg_m3", "Pa",   "N",   "m2",    "Hz"};
  std::vector<std::size_t> matches;
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (const char* unit : kUnits) {
      if (header[i] == signal + "_" + unit) matches.push_back(i);
    }
  }
  if (matches.empty()) return std::nullopt;
  if (matches.size() > 1) {
    std::vector<std::string> names;
    for (std::size_t i : matches) names.push_back(header[i]);
    throw InputError(where + ": --signal " + signal + ": ambiguous, matches " + JoinNames(names) +
                     "; give the full column name");
  }
  return matches.front();
}

Signal ReadSignalCsv(const std::string& path, const std::string& signal) {
  // A regular file of bounded size only: a FIFO or a device would block or never end.
  return ParseSignalCsv(ReadRegularTextFile(path, kMaxTimeHistoryFileBytes, "time history"), path,
                        signal);
}

Signal ParseSignalCsv(const std::string& text, const std::string& source,
                      const std::string& signal) {
  std::istringstream in(text);
  return ParseSignalCsv(in, source, signal);
}

Signal ParseSignalCsv(std::istream& in, const std::string& source, const std::string& signal) {
  Signal out;
  out.source = source;
  std::vector<std::string> header;
  std::size_t time_column = 0, signal_column = 0, header_line = 0;
  std::string line;
  for (std::size_t line_number = 1; std::getline(in, line); ++line_number) {
    const std::string_view content = Trim(line);
    if (content.empty() || content.front() == '#') continue;
    const std::vector<std::string_view> fields = SplitFields(content);
    if (header.empty()) {
      header.assign(fields.begin(), fields.end());
      header_line = line_number;
      const auto time_it = std::find(header.begin(), header.end(), "time_s");
      if (time_it == header.end()) {
        throw InputError(Where(source, line_number) + ": no column 'time_s' (the sample time in " +
                         "seconds); columns: " + JoinNames(header));
      }
      time_column = static_cast<std::size_t>(time_it - header.begin());
      const std::optional<std::size_t> column =
          FindSignalColumn(header, signal, Where(source, line_number));
      if (!column) {
        throw InputError(Where(source, line_number) + ": --signal " + signal +
                         ": no such column (neither '" + signal + "' nor '" + signal +
                         "_<unit>'); columns: " + JoinNames(header));
      }
      signal_column = *column;
      out.column = header[signal_column];
      continue;
    }
    // A last line without its end of line that does not parse is a row cut short (a recording
    // whose writer was killed): dropped with a warning. One that parses is kept (a hand-written
    // file whose last line lacks its newline).
    const bool unterminated = in.eof();
    double t = 0, v = 0;
    try {
      if (fields.size() != header.size()) {
        throw InputError(Where(source, line_number) + ": expected " +
                         std::to_string(header.size()) + " fields as in the header (line " +
                         std::to_string(header_line) + "), got " + std::to_string(fields.size()));
      }
      t = ParseNumber(fields[time_column], Where(source, line_number, time_column + 1), "time_s");
      v = ParseNumber(fields[signal_column], Where(source, line_number, signal_column + 1),
                      out.column);
      if (!out.time_s.empty() && !(t > out.time_s.back())) {
        throw InputError(Where(source, line_number, time_column + 1) +
                         ": time_s: times must increase strictly, got " + Number(t) + " after " +
                         Number(out.time_s.back()));
      }
    } catch (const InputError& e) {
      if (!unterminated) throw;
      out.warnings.push_back(Where(source, line_number) +
                             ": the last line has no end of line and does not parse (" + e.what() +
                             "): a row cut short; dropped");
      break;
    }
    out.time_s.push_back(t);
    out.value.push_back(v);
  }
  if (header.empty()) throw InputError(source + ": no header line (the file is empty)");
  if (out.time_s.size() < 2) {
    throw InputError(source + ": fewer than two data rows");
  }
  return out;
}

// --- the comparison ----------------------------------------------------------------------------

std::vector<double> ResampleLinear(const Signal& s, double from_s, double dt_s, std::size_t count) {
  const std::vector<double>& t = s.time_s;
  const std::vector<double>& v = s.value;
  std::vector<double> out(count);
  std::size_t i = 0;  // t[i] <= time <= t[i + 1]
  for (std::size_t j = 0; j < count; ++j) {
    const double time = std::clamp(from_s + static_cast<double>(j) * dt_s, t.front(), t.back());
    while (i + 2 < t.size() && t[i + 1] < time) ++i;
    const double w = (time - t[i]) / (t[i + 1] - t[i]);
    out[j] = (1.0 - w) * v[i] + w * v[i + 1];  // exact at both ends (w = 0 or 1)
  }
  return out;
}

Comparison CompareSignals(const Signal& a, const Signal& b, const ComparisonOptions& options) {
  const double from = options.from_s, to = options.to_s;
  if (!std::isfinite(from) || !std::isfinite(to) || !(to > from)) {
    throw InputError("--from " + Number(from) + " --to " + Number(to) +
                     ": the window must be finite with --to after --from");
  }
  CheckWindow(a, from, to);
  CheckWindow(b, from, to);
  double dt = options.dt_s ? *options.dt_s
                           : std::max(MedianInterval(a, from, to), MedianInterval(b, from, to));
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("--dt " + Number(dt) + ": must be > 0");
  // A whole number of intervals spans [from, to]; dt is adjusted to it (by under half an interval).
  const double intervals = std::round((to - from) / dt);
  if (intervals + 1 < static_cast<double>(kMinGridPoints)) {
    throw InputError("window [" + Number(from) + ", " + Number(to) + "] s holds " +
                     Number(intervals + 1) + " grid points at dt = " + Number(dt) +
                     " s; need at least " + std::to_string(kMinGridPoints) +
                     " (a longer window or a smaller --dt)");
  }
  for (const Signal* s : {&a, &b}) {
    if (IsConstantOver(*s, from, to)) {
      throw InputError(s->source + ": " + s->column + " is constant over [" + Number(from) + ", " +
                       Number(to) + "] s: no spectrum to compare");
    }
  }
  Comparison c;
  c.from_s = from;
  c.to_s = to;
  c.samples = static_cast<std::size_t>(intervals) + 1;
  c.dt_s = (to - from) / intervals;
  c.a =
      ComputeAmplitudeSpectrum(ResampleLinear(a, from, c.dt_s, c.samples), c.dt_s, options.window);
  c.b =
      ComputeAmplitudeSpectrum(ResampleLinear(b, from, c.dt_s, c.samples), c.dt_s, options.window);
  c.eta_a = ComputeIndices(c.a, options.max_omega_rad_s);
  c.eta_b = ComputeIndices(c.b, options.max_omega_rad_s);
  c.similarity = CompareIndices(c.eta_a, c.eta_b);
  return c;
}

void WriteSpectrumCsv(std::ostream& os, const Comparison& c) {
  os << "omega_rad_s,frequency_Hz,amplitude_a,amplitude_b\n";
  for (std::size_t i = 0; i < c.a.omega_rad_s.size(); ++i) {
    const double omega = c.a.omega_rad_s[i];
    os << Number(omega) << ',' << Number(omega / (2.0 * kPi)) << ',' << Number(c.a.amplitude[i])
       << ',' << Number(c.b.amplitude[i]) << '\n';
  }
}

}  // namespace parasim::analysis
