// libFuzzer harness of parasim-server's configuration (server/app/server_config.h): YAML text as
// read from config/server.yaml, then the manager options made of it. The contract: bad text is an
// InputError naming the file, the line and the key; nothing else may come out.
#include <cstddef>
#include <cstdint>
#include <string>

#include "app/server_config.h"
#include "common/error.h"
#include "input_error.h"

namespace {
const char* const kOrigin = "/nonexistent/config/server.yaml";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  parasim::app::ServerConfig config;
  try {
    // Relative paths resolve against the origin's folder, lexically: nothing is opened.
    parasim::app::LoadServerConfigFromString(text, kOrigin, &config);
    (void)parasim::app::ToManagerOptions(config);
  } catch (const parasim::InputError& e) {
    // The contract: a clear error naming the file. Any other exception escapes and is a finding.
    parasim::fuzz::CheckNamesInput(e.what(), {kOrigin + std::string(":")});
  }
  return 0;
}
