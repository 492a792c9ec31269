// `parasim spectrum A.csv B.csv --signal q --from T0 --to T1`: the spectral comparison of one
// signal in two CSV files (a parasim time history or a flight log) by the index of similarity
// (Guglieri 2012; MODEL.md, "Results"; the method and the file layouts in docs/spectrum.md).
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

namespace parasim::app {

struct SpectrumOptions {
  std::string a_path;        ///< signal a (the numerator of I_k)
  std::string b_path;        ///< signal b
  std::string signal = "q";  ///< a column name or a short name (q -> q_deg_s)
  double from_s = 0;
  double to_s = 0;
  std::optional<double> dt_s;              ///< common grid interval; default the coarser signal's
  std::string window = "hann";             ///< "hann" or "none"
  std::optional<double> max_frequency_Hz;  ///< band of the indices; default up to Nyquist
  std::string out_path;                    ///< empty: no spectrum CSV
};

/// Runs it; returns the process exit code: 0 done, 2 bad input (files, columns, window).
int RunSpectrum(const SpectrumOptions& options, std::ostream& out, std::ostream& err);

}  // namespace parasim::app
