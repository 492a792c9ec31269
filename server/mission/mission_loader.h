// Loading and validating a mission file (YAML). Nothing runs before the whole file has been
// checked: unknown keys, missing fields, wrong types, out-of-range values, non-monotonic tables,
// reefing fractions that do not sum to 1, triggers naming unknown events.
#pragma once

#include <string>

#include "mission/mission.h"

namespace parasim::mission {

/// Reads the mission at path. Table paths inside are relative to the file's folder.
/// Throws parasim::InputError with "file:line: field.path: what is wrong; allowed: ...".
Mission LoadMission(const std::string& path);

/// Same, from YAML text; `origin` names it in messages, `base_dir` resolves table paths.
Mission LoadMissionFromString(const std::string& yaml_text, const std::string& origin,
                              const std::string& base_dir);

}  // namespace parasim::mission
