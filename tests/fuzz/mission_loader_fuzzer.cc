// libFuzzer harness of the mission loader (server/mission/mission_loader.h) as the server runs it
// on a client's inline mission (CREATE with mission_yaml): YAML text whose tables may only be
// files of the server's folders, here the repository's config/missions and config/aero (the
// shipped config/server.yaml's missions_dir and table_dirs). A table path the fuzzer makes up is
// opened only if it lies inside them; every other path is refused unopened (FileAccess).
// The contract: bad text is an InputError naming the file, the line and the field; nothing else
// may come out (another exception, a crash, a sanitizer report, a hang).
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "input_error.h"
#include "mission/mission_loader.h"

namespace {

const std::string kMissionsDir = std::string(PARASIM_SOURCE_DIR) + "/config/missions";
const std::string kTablesDir = std::string(PARASIM_SOURCE_DIR) + "/config/aero";
// Tables of the kinds config/ has none of (a tabulated atmosphere, a 2-D payload table).
const std::string kFuzzTablesDir = std::string(PARASIM_SOURCE_DIR) + "/tests/fuzz/tables";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  parasim::mission::FileAccess access;
  access.allowed_folders = {kMissionsDir, kTablesDir, kFuzzTablesDir};
  try {
    (void)parasim::mission::LoadMissionFromString(text, "inline.yaml", kMissionsDir, access);
  } catch (const parasim::InputError& e) {
    // The contract: a clear error, naming the mission or the table at fault (a table's path is
    // resolved under the folders). Any other exception escapes and is a finding.
    parasim::fuzz::CheckNamesInput(
        e.what(), {"inline.yaml:", kMissionsDir + "/", kTablesDir + "/", kFuzzTablesDir + "/"});
  }
  return 0;
}
