// Loading and validating a mission file (YAML). Nothing runs before the whole file has been
// checked: unknown keys, missing fields, wrong types, out-of-range values, non-monotonic tables,
// reefing fractions that do not sum to 1, triggers naming unknown events.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "mission/mission.h"

namespace parasim::mission {

/// Which files a mission may name (its tables). The default reads any path: `parasim run` on
/// the user's own mission. A server reading a client's inline mission lists its folders: every
/// table path must then lie under one of them, checked on the absolute, lexically normalised
/// path (no "..": the file opened is that path) and again once symbolic links are resolved. A
/// path outside is refused with one message that says nothing about the file (whether it exists,
/// what it holds), so that a client can neither read nor probe the server's other files.
struct FileAccess {
  /// Empty: anywhere. Otherwise the allowed folders, as configured (named so in messages).
  std::vector<std::string> allowed_folders;
};

/// Reads the mission at path. Table paths inside are relative to the file's folder.
/// Throws parasim::InputError with "file:line: field.path: what is wrong; allowed: ...".
Mission LoadMission(const std::string& path);

/// Same, from YAML text; `origin` names it in messages, `base_dir` resolves table paths, `access`
/// says where those may be.
Mission LoadMissionFromString(const std::string& yaml_text, const std::string& origin,
                              const std::string& base_dir, const FileAccess& access = {});

/// Same, from a parsed document (a campaign's dispersed copy of a mission already read, without
/// emitting and parsing it again). Messages name `origin` and the field, with a line only where
/// the node still has its mark (yaml-cpp's Clone drops them). The fingerprint covers `identity`
/// (what the document is made from, e.g. the base mission's text and the values set in it) and
/// the tables.
Mission LoadMissionFromNode(const YAML::Node& root, const std::string& identity,
                            const std::string& origin, const std::string& base_dir,
                            const FileAccess& access = {});

/// The file `path` names (relative to `base_dir`), lexically normal; with `access` restricted,
/// also absolute, and it must lie under one of access's folders, symbolic links resolved, else
/// InputError with one message whatever lies there (what an inline mission's table paths get).
/// For the other files a client's text names (a campaign's base mission and wind profiles).
std::string ResolveAllowedPath(const std::string& path, const std::string& base_dir,
                               const FileAccess& access);

}  // namespace parasim::mission
