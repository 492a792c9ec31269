// Spectral comparison of two signals by the index of similarity (MODEL.md, "Results"; G. Guglieri,
// "Parachute-Payload System Flight Dynamics and Trajectory Simulation", Int. J. Aerospace
// Engineering 2012, article 182907, where it compares pitch-rate spectra of flight and simulation).
//
// From the amplitude spectrum A_i at the angular frequencies w_i (i = 1..N) of a window of a
// signal:
//   s0 = sum A_i,  s1 = sum A_i w_i,  s2 = sum A_i w_i^2
//   eta1 = s0 / N (mean amplitude),  eta2 = s1 / s0 (mean frequency),  eta3 = sqrt(s2 / s0)
//   I_k = eta_k(a) / eta_k(b),  k = 1, 2, 3
// I_2, I_3 near 1: the two signals' natural frequency ranges match; I_1 compares mean amplitude.
//
// Method (docs/spectrum.md): both signals are resampled linearly onto one uniform grid over
// [from, to]; the window's mean is removed, a periodic Hann window applied (optional), and the
// DFT taken (radix-2 FFT, Bluestein's algorithm for other lengths). Lines i = 1..floor(n/2) (the
// zero-frequency line is left out) at w_i = 2 pi i / (n dt); A_i is the single-sided amplitude,
// corrected for the window's coherent gain, so that a sine of amplitude a centred on a line gives
// A_i = a there (with Hann also a/2 on each neighbour). The indices sum over all these lines or
// over those up to a given frequency.
//
// Errors in files and arguments throw parasim::InputError with the file, line and column.
#pragma once

#include <complex>
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

namespace parasim::analysis {

/// A real signal sampled at strictly increasing times (not necessarily uniform).
struct Signal {
  std::string source;  ///< where it came from, for messages (a file name)
  std::string column;  ///< the column's name
  std::vector<double> time_s;
  std::vector<double> value;
  /// What was skipped and why (a torn last line), for the reader to show.
  std::vector<std::string> warnings;
};

enum class Window { kNone, kHann };

/// Single-sided amplitude spectrum, lines 1..floor(n/2).
struct AmplitudeSpectrum {
  std::vector<double> omega_rad_s;  ///< w_i = 2 pi i / (n dt)
  std::vector<double> amplitude;    ///< A_i, in the signal's unit
};

/// The spectral moments and indices of one spectrum (header comment).
struct SpectralIndices {
  std::size_t lines = 0;  ///< N
  double s0 = 0, s1 = 0, s2 = 0;
  double eta1 = 0;  ///< signal unit
  double eta2_rad_s = 0;
  double eta3_rad_s = 0;
};

/// The index of similarity I_k = eta_k(a) / eta_k(b).
struct Similarity {
  double i1 = 0, i2 = 0, i3 = 0;
};

/// Discrete Fourier transform X_k = sum_n x_n exp(-2 pi i k n / N), any N >= 1: radix-2 for powers
/// of two, Bluestein's chirp-z for the others (O(N log N) either way).
std::vector<std::complex<double>> Dft(const std::vector<std::complex<double>>& x);

/// The amplitude spectrum of n >= 2 uniformly sampled values dt_s apart (mean removed, window).
AmplitudeSpectrum ComputeAmplitudeSpectrum(const std::vector<double>& samples, double dt_s,
                                           Window window = Window::kHann);

/// Moments and indices over the lines at or below max_omega_rad_s (all lines if not given);
/// throws InputError if there is no such line or every amplitude is zero (a constant signal).
SpectralIndices ComputeIndices(const AmplitudeSpectrum& spectrum,
                               std::optional<double> max_omega_rad_s = std::nullopt);

Similarity CompareIndices(const SpectralIndices& a, const SpectralIndices& b);

// --- signals from files -----------------------------------------------------------------------

/// The column a signal name selects among a CSV header's names: the name itself if present,
/// otherwise the one column "<name>_<unit>" with a parasim unit suffix (q -> q_deg_s,
/// alpha -> alpha_deg, drogue.riser_force -> drogue.riser_force_N). nullopt if none; throws
/// InputError if several match.
std::optional<std::size_t> FindSignalColumn(const std::vector<std::string>& header,
                                            const std::string& signal, const std::string& where);

/// Reads time_s and the selected signal from a CSV file: parasim's time history or the flight-log
/// layout `time_s,<signal>[,...]` (docs/spectrum.md); '#' starts a comment line, blank lines are
/// skipped, other columns are not parsed. Throws InputError: missing file, missing column (the
/// message lists the columns), a field that is not a finite number (file:line:column), times not
/// strictly increasing, fewer than two rows. A last line without its end of line that does not
/// parse is a row cut short (a killed recording): dropped, with a warning in Signal::warnings.
Signal ReadSignalCsv(const std::string& path, const std::string& signal);
/// The same from a stream or from text in memory; `source` names it in messages.
Signal ParseSignalCsv(std::istream& in, const std::string& source, const std::string& signal);
Signal ParseSignalCsv(const std::string& text, const std::string& source,
                      const std::string& signal);

// --- the comparison --------------------------------------------------------------------------

struct ComparisonOptions {
  double from_s = 0;
  double to_s = 0;
  /// Grid interval; default the larger of the two signals' median sample intervals over the
  /// window (the coarser signal is not upsampled, the finer one is not anti-alias filtered).
  std::optional<double> dt_s;
  Window window = Window::kHann;
  /// Upper end of the band the indices sum over (all lines up to the Nyquist frequency if not
  /// given). The indices weigh each line by A (and w, w^2), so a broadband floor (sensor noise,
  /// interpolation error, rounding) over many lines can dominate eta2 and eta3: limit the band to
  /// where the motion is.
  std::optional<double> max_omega_rad_s;
};

/// Linear interpolation of a signal at `count` times from_s + j dt_s, j = 0..count-1 (inside its
/// time span, checked by the caller).
std::vector<double> ResampleLinear(const Signal& signal, double from_s, double dt_s,
                                   std::size_t count);

struct Comparison {
  double from_s = 0, to_s = 0;
  double dt_s = 0;          ///< the common grid's interval
  std::size_t samples = 0;  ///< grid points in [from, to]
  AmplitudeSpectrum a, b;   ///< on the same lines
  SpectralIndices eta_a, eta_b;
  Similarity similarity;
};

/// Resamples both signals onto the grid over [from, to] and compares their spectra. Throws
/// InputError if the window is empty or outside either signal's time span, the grid has fewer
/// than 8 points, or a signal is constant over the window.
Comparison CompareSignals(const Signal& a, const Signal& b, const ComparisonOptions& options);

/// The two spectra as CSV: omega_rad_s,frequency_Hz,amplitude_a,amplitude_b.
void WriteSpectrumCsv(std::ostream& os, const Comparison& comparison);

}  // namespace parasim::analysis
