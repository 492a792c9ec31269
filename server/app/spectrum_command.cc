// `parasim spectrum`: read both files, compare their spectra, print the indices.
#include "app/spectrum_command.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <ostream>

#include "analysis/spectrum.h"
#include "common/error.h"

namespace parasim::app {

namespace {

constexpr double kPi = 3.14159265358979323846;

void PrintRow(std::ostream& out, const char* label, const std::string& path,
              const analysis::SpectralIndices& eta) {
  char line[512];
  std::snprintf(line, sizeof line, "  %-2s %-36s %14.6g %14.6g %14.6g\n", label, path.c_str(),
                eta.eta1, eta.eta2_rad_s, eta.eta3_rad_s);
  out << line;
}

}  // namespace

int RunSpectrum(const SpectrumOptions& options, std::ostream& out, std::ostream& err) {
  analysis::ComparisonOptions compare;
  compare.from_s = options.from_s;
  compare.to_s = options.to_s;
  compare.dt_s = options.dt_s;
  if (options.window == "hann") {
    compare.window = analysis::Window::kHann;
  } else if (options.window == "none") {
    compare.window = analysis::Window::kNone;
  } else {
    err << "error: --window " << options.window << ": allowed: hann, none\n";
    return 2;
  }
  if (options.max_frequency_Hz) {
    if (!(*options.max_frequency_Hz > 0) || !std::isfinite(*options.max_frequency_Hz)) {
      err << "error: --max-frequency " << *options.max_frequency_Hz << ": must be > 0 Hz\n";
      return 2;
    }
    compare.max_omega_rad_s = 2 * kPi * *options.max_frequency_Hz;
  }
  analysis::Comparison c;
  std::string column_a, column_b;
  try {
    const analysis::Signal a = analysis::ReadSignalCsv(options.a_path, options.signal);
    const analysis::Signal b = analysis::ReadSignalCsv(options.b_path, options.signal);
    for (const analysis::Signal* signal : {&a, &b}) {
      for (const std::string& warning : signal->warnings) err << "warning: " << warning << "\n";
    }
    column_a = a.column;
    column_b = b.column;
    c = analysis::CompareSignals(a, b, compare);
  } catch (const InputError& e) {
    err << "error: " << e.what() << "\n";
    return 2;
  }
  if (!options.out_path.empty()) {
    std::ofstream file(options.out_path);
    if (!file) {
      err << "error: --out " << options.out_path << ": cannot write: " << std::strerror(errno)
          << "\n";
      return 2;
    }
    analysis::WriteSpectrumCsv(file, c);
    if (!file.flush()) {
      err << "error: --out " << options.out_path << ": write failed\n";
      return 2;
    }
  }

  char line[512];
  const std::string columns = column_a == column_b ? column_a : column_a + " / " + column_b;
  std::snprintf(line, sizeof line,
                "Spectral comparison of %s over [%.6g, %.6g] s\n"
                "  grid: %zu samples, dt = %.6g s (both signals resampled linearly), %s window\n"
                "  indices over %zu lines, %.6g to %.6g rad/s\n\n",
                columns.c_str(), c.from_s, c.to_s, c.samples, c.dt_s,
                compare.window == analysis::Window::kHann ? "Hann" : "no", c.eta_a.lines,
                c.a.omega_rad_s.front(), c.a.omega_rad_s[c.eta_a.lines - 1]);
  out << line;
  std::snprintf(line, sizeof line, "  %-2s %-36s %14s %14s %14s\n", "", "file", "eta1",
                "eta2 rad/s", "eta3 rad/s");
  out << line;
  PrintRow(out, "a", options.a_path, c.eta_a);
  PrintRow(out, "b", options.b_path, c.eta_b);
  std::snprintf(line, sizeof line,
                "\nIndex of similarity (a / b)\n  I1 = %.6f\n  I2 = %.6f\n  I3 = %.6f\n",
                c.similarity.i1, c.similarity.i2, c.similarity.i3);
  out << line;
  if (!options.out_path.empty()) out << "Spectra: " << options.out_path << "\n";
  return 0;
}

}  // namespace parasim::app
