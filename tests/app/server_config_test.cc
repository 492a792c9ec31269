// Tests of server/app/server_config.cc: the shipped configuration (it documents every key), the
// folders an inline mission may read from, ids that are not identifiers, the scheduler's bulk
// threads and the limits.
#include "app/server_config.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/error.h"

namespace parasim::app {
namespace {

namespace fs = std::filesystem;

const std::string kSource = PARASIM_SOURCE_DIR;

// The message of the InputError `call` throws ("" if it throws none).
template <typename Call>
std::string InputErrorOf(Call&& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// The InputError message of loading the file at `path` ("" if it loads).
std::string ErrorOfPath(const std::string& path) {
  ServerConfig config;
  return InputErrorOf([&] { LoadServerConfig(path, &config); });
}

// The InputError message of loading `yaml` as a configuration file ("" if it loads).
std::string ErrorOf(const std::string& yaml) {
  // A file of this test's own (ctest runs the tests of this suite in parallel processes), named
  // server_config_test.yaml as the messages expect.
  const fs::path folder = fs::path(::testing::TempDir()) /
                          ("server_config_test_" + std::to_string(::getpid()) + "_" +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(folder);
  const std::string path = (folder / "server_config_test.yaml").string();
  std::ofstream(path) << yaml;
  return ErrorOfPath(path);
}

TEST(ServerConfigTest, TheShippedConfigurationListsTheFoldersInlineMissionsMayRead) {
  ServerConfig config;
  LoadServerConfig(kSource + "/config/server.yaml", &config);
  EXPECT_EQ(fs::path(config.missions_dir), fs::path(kSource + "/config/missions"));
  ASSERT_EQ(config.table_dirs.size(), 1u);
  EXPECT_EQ(fs::path(config.table_dirs[0]), fs::path(kSource + "/config/aero"));
  const session::ManagerOptions options = ToManagerOptions(config);
  EXPECT_EQ(options.table_dirs, config.table_dirs);
}

// The keys an "unknown key; allowed: a, b, c" message of the loader lists.
std::vector<std::string> AllowedKeys(const std::string& message) {
  const std::string marker = "allowed: ";
  const size_t at = message.find(marker);
  EXPECT_NE(at, std::string::npos) << message;
  std::vector<std::string> keys;
  if (at == std::string::npos) return keys;
  std::stringstream list(message.substr(at + marker.size()));
  std::string key;
  while (std::getline(list, key, ',')) {
    key.erase(0, key.find_first_not_of(' '));
    keys.push_back(key);
  }
  return keys;
}

// config/server.yaml says it shows every key: each key the loader knows, at the top and under
// `limits`, is in it.
TEST(ServerConfigTest, TheShippedConfigurationDocumentsEveryKey) {
  const YAML::Node shipped = YAML::LoadFile(kSource + "/config/server.yaml");
  const std::vector<std::string> top = AllowedKeys(ErrorOf("no_such_key: 1\n"));
  const std::vector<std::string> limits = AllowedKeys(ErrorOf("limits: {no_such_key: 1}\n"));
  EXPECT_GE(top.size(), 13u);
  EXPECT_GE(limits.size(), 8u);
  for (const std::string& key : top) EXPECT_TRUE(shipped[key]) << key << " is not in the file";
  for (const std::string& key : limits) {
    EXPECT_TRUE(shipped["limits"][key]) << "limits." << key << " is not in the file";
  }
}

TEST(ServerConfigTest, MaxRunSamplesReachesTheSessionsLimitsAndIsNotNegative) {
  ServerConfig shipped;
  LoadServerConfig(kSource + "/config/server.yaml", &shipped);
  EXPECT_EQ(shipped.max_run_samples, ServerConfig{}.max_run_samples)
      << "the file shows the default";
  EXPECT_EQ(ToManagerOptions(shipped).limits.max_run_samples, 0) << "0: no limit";
  const std::string path = ::testing::TempDir() + "/server_config_run_samples.yaml";
  std::ofstream(path) << "limits:\n  max_run_samples: 500\n";
  ServerConfig config;
  LoadServerConfig(path, &config);
  EXPECT_EQ(ToManagerOptions(config).limits.max_run_samples, 500);
  const std::string negative = ErrorOf("limits: {max_run_samples: -1}\n");
  EXPECT_NE(negative.find("limits.max_run_samples: allowed: an integer >= 0"), std::string::npos)
      << negative;
  const std::string fraction = ErrorOf("limits: {max_run_samples: 2.5}\n");
  EXPECT_NE(fraction.find("limits.max_run_samples: expected an integer"), std::string::npos)
      << fraction;
}

TEST(ServerConfigTest, RecordingFailureIsContinueOrPauseAndReachesTheManager) {
  ServerConfig shipped;
  LoadServerConfig(kSource + "/config/server.yaml", &shipped);
  EXPECT_EQ(shipped.recording_failure, "continue") << "the file shows the default";
  EXPECT_FALSE(ToManagerOptions(shipped).pause_on_recording_failure);
  const std::string path = ::testing::TempDir() + "/server_config_recording_failure.yaml";
  std::ofstream(path) << "recording_failure: pause\n";
  ServerConfig config;
  LoadServerConfig(path, &config);
  EXPECT_TRUE(ToManagerOptions(config).pause_on_recording_failure);
  const std::string bad = ErrorOf("recording_failure: stop\n");
  EXPECT_NE(bad.find("recording_failure: 'stop'; allowed: continue, pause"), std::string::npos)
      << bad;
}

TEST(ServerConfigTest, CheckpointIntervalReachesTheSessionsLimitsAndIsNotNegative) {
  ServerConfig shipped;
  LoadServerConfig(kSource + "/config/server.yaml", &shipped);
  EXPECT_EQ(shipped.checkpoint_interval_s, ServerConfig{}.checkpoint_interval_s);
  EXPECT_EQ(ToManagerOptions(shipped).limits.checkpoint_interval_s, 0) << "0: none";
  const std::string path = ::testing::TempDir() + "/server_config_checkpoints.yaml";
  std::ofstream(path) << "checkpoint_interval_s: 12.5\n";
  ServerConfig config;
  LoadServerConfig(path, &config);
  EXPECT_EQ(ToManagerOptions(config).limits.checkpoint_interval_s, 12.5);
  for (const char* bad : {"checkpoint_interval_s: -1\n", "checkpoint_interval_s: .inf\n"}) {
    const std::string error = ErrorOf(bad);
    EXPECT_NE(error.find("checkpoint_interval_s: allowed: a number of simulated seconds >= 0"),
              std::string::npos)
        << error;
  }
}

TEST(ServerConfigTest, TableDirsMustBeAListOfFolders) {
  const std::string scalar = ErrorOf("table_dirs: aero\n");
  EXPECT_NE(scalar.find("table_dirs: expected a list of folders"), std::string::npos) << scalar;
  const std::string empty = ErrorOf("table_dirs: ['']\n");
  EXPECT_NE(empty.find("table_dirs: an empty folder path"), std::string::npos) << empty;
  EXPECT_EQ(ErrorOf("table_dirs: []\n"), "");
}

// The InputError message of PrepareFolders ("" if it passes).
std::string FoldersError(const ServerConfig& config) {
  return InputErrorOf([&] { PrepareFolders(config, "server.yaml"); });
}

TEST(ServerConfigTest, TheShippedFoldersArePreparedAndAMissingDataDirIsMade) {
  ServerConfig config;
  LoadServerConfig(kSource + "/config/server.yaml", &config);
  const fs::path data = fs::path(::testing::TempDir()) /
                        ("server_config_test_data_" + std::to_string(::getpid())) / "a" / "b";
  fs::remove_all(data.parent_path().parent_path());
  config.data_dir = data.string();
  EXPECT_EQ(FoldersError(config), "");
  EXPECT_TRUE(fs::is_directory(data));
  EXPECT_TRUE(fs::is_empty(data)) << "the write probe is left behind";
  config.data_dir = "";  // no recordings: nothing to make
  EXPECT_EQ(FoldersError(config), "");
  fs::remove_all(data.parent_path().parent_path());
}

TEST(ServerConfigTest, FoldersThatAreNotThereOrAreFilesAreRefusedByKey) {
  const fs::path root =
      fs::path(::testing::TempDir()) / ("server_config_test_folders_" + std::to_string(::getpid()));
  fs::create_directories(root);
  const std::string file = (root / "plain_file").string();
  std::ofstream(file) << "not a folder\n";
  ServerConfig base;
  base.missions_dir = root.string();
  base.data_dir = "";

  ServerConfig missions = base;
  missions.missions_dir = (root / "missing").string();
  EXPECT_EQ(FoldersError(missions), "server.yaml: missions_dir: '" + missions.missions_dir +
                                        "' is not a folder (it does not exist)");
  missions.missions_dir = file;
  EXPECT_EQ(FoldersError(missions), "server.yaml: missions_dir: '" + file + "' is not a folder");

  ServerConfig tables = base;
  tables.table_dirs = {root.string(), file};
  EXPECT_EQ(FoldersError(tables), "server.yaml: table_dirs: '" + file + "' is not a folder");

  // A data directory below a file cannot be made, whoever runs the test (root included).
  ServerConfig data = base;
  data.data_dir = file + "/recordings";
  EXPECT_EQ(FoldersError(data),
            "server.yaml: data_dir: '" + data.data_dir + "' cannot be created: Not a directory");
  data.data_dir = file;  // a file where the folder should be
  EXPECT_EQ(FoldersError(data),
            "server.yaml: data_dir: '" + file + "' cannot be created: Not a directory");

  // A folder given on the command line is said to come from there, the file's from the file.
  ServerConfig both = base;
  both.missions_dir = (root / "missing").string();
  both.data_dir = file + "/recordings";
  EXPECT_EQ(
      InputErrorOf([&] { PrepareFolders(both, "server.yaml", {"data_dir"}); }),
      "server.yaml: missions_dir: '" + both.missions_dir + "' is not a folder (it does not exist)");
  both.missions_dir = root.string();
  EXPECT_EQ(InputErrorOf([&] { PrepareFolders(both, "server.yaml", {"data_dir"}); }),
            "command line: data_dir: '" + both.data_dir + "' cannot be created: Not a directory");
  fs::remove_all(root);
}

TEST(ServerConfigTest, AServerIdMustBeAnIdentifier) {
  for (const std::string id : {"'..'", "'.hidden'", "'a/b'"}) {
    const std::string message = ErrorOf("server_id: " + id + "\n");
    EXPECT_NE(message.find("server_id: invalid server id"), std::string::npos) << message;
  }
}

TEST(ServerConfigTest, BulkThreadsAndTheirNiceValueReachTheManagerWithinTheirRanges) {
  const std::string path = ::testing::TempDir() + "/server_config_bulk.yaml";
  std::ofstream(path) << "bulk_threads: 3\nbulk_nice: 15\n";
  ServerConfig config;
  LoadServerConfig(path, &config);
  const session::ManagerOptions options = ToManagerOptions(config);
  EXPECT_EQ(options.bulk_threads, 3);
  EXPECT_EQ(options.bulk_nice, 15);
  EXPECT_EQ(ErrorOf("bulk_threads: 0\n"), "");  // the workers do bulk work
  const std::string threads = ErrorOf("bulk_threads: -1\n");
  EXPECT_NE(threads.find("bulk_threads: allowed: 0 to 64"), std::string::npos) << threads;
  const std::string nice = ErrorOf("bulk_nice: 20\n");
  EXPECT_NE(nice.find("bulk_nice: allowed: 0 to 19"), std::string::npos) << nice;
  const std::string typo = ErrorOf("bulk_nices: 3\n");
  EXPECT_NE(typo.find("bulk_threads, bulk_nice"), std::string::npos) << typo;
}

TEST(ServerConfigTest, TheBulkPolicyIsNiceByDefaultOrIdleAndNothingElse) {
  EXPECT_EQ(ToManagerOptions(ServerConfig{}).bulk_policy, session::BulkPolicy::kNice);
  const std::string path = ::testing::TempDir() + "/server_config_bulk_policy.yaml";
  std::ofstream(path) << "bulk_policy: idle\nbulk_spare_cpu: true\n";
  ServerConfig config;
  LoadServerConfig(path, &config);
  const session::ManagerOptions options = ToManagerOptions(config);
  EXPECT_EQ(options.bulk_policy, session::BulkPolicy::kIdle);
  EXPECT_TRUE(options.bulk_spare_cpu);
  EXPECT_EQ(ErrorOf("bulk_policy: nice\n"), "");
  const std::string other = ErrorOf("bulk_policy: batch\n");
  EXPECT_NE(other.find("bulk_policy: 'batch'; allowed: nice, idle"), std::string::npos) << other;
  const std::string list = ErrorOf("bulk_policy: [idle]\n");
  EXPECT_NE(list.find("bulk_policy"), std::string::npos) << list;
}

TEST(ServerConfigTest, CpuPartitionIsWhileBulkByDefaultAndOneOfThreeModes) {
  EXPECT_EQ(ServerConfig{}.cpu_partition, "while_bulk");
  EXPECT_TRUE(ToManagerOptions(ServerConfig{}).partition_while_bulk);
  const std::string path = ::testing::TempDir() + "/server_config_cpu_partition.yaml";
  for (const auto& [text, mode] : std::vector<std::pair<std::string, std::string>>{
           {"off", "off"},
           {"always", "always"},
           {"while_bulk", "while_bulk"},
           {"true", "always"},  // the boolean of earlier versions
           {"false", "off"}}) {
    std::ofstream(path) << "cpu_partition: " << text << "\n";
    ServerConfig config;
    LoadServerConfig(path, &config);
    EXPECT_EQ(config.cpu_partition, mode) << text;
    EXPECT_EQ(ToManagerOptions(config).partition_while_bulk, mode == "while_bulk") << text;
  }
  const std::string word = ErrorOf("cpu_partition: lowest\n");
  EXPECT_NE(word.find(":1: cpu_partition: 'lowest'; allowed: off, always, while_bulk"),
            std::string::npos)
      << word;
  const std::string list = ErrorOf("cpu_partition: [always]\n");
  EXPECT_NE(list.find(":1: cpu_partition: expected a string"), std::string::npos) << list;
  const std::string typo = ErrorOf("cpu_partitions: true\n");
  EXPECT_NE(typo.find("bulk_policy, cpu_partition, log_level"), std::string::npos) << typo;
}

TEST(ServerConfigTest, AKeyThatIsNotANameIsAnErrorNamingItsLine) {
  // YAML allows a list, a map or nothing as a key; no setting is named so.
  const std::string list = ErrorOf("server_id: a\n? [x, y]\n: 1\n");
  EXPECT_NE(list.find("server_config_test.yaml:2: keys must be names, got a list"),
            std::string::npos)
      << list;
  const std::string map = ErrorOf("{a: 1}: 2\n");
  EXPECT_NE(map.find(":1: keys must be names, got a map"), std::string::npos) << map;
  const std::string empty = ErrorOf("limits: {~: 3}\n");
  EXPECT_NE(empty.find("limits: keys must be names, got an empty key"), std::string::npos) << empty;
}

TEST(ServerConfigTest, TheTextIsReadFromARegularFileOnly) {
  const std::string folder = ErrorOfPath(::testing::TempDir());
  EXPECT_NE(folder.find("is a folder; the server configuration must be a regular file"),
            std::string::npos)
      << folder;
  const std::string missing = ErrorOfPath(::testing::TempDir() + "/no_such_server.yaml");
  EXPECT_NE(missing.find("cannot open the file for reading"), std::string::npos) << missing;
}

TEST(ServerConfigTest, TextLoadsLikeTheFileItCameFrom) {
  ServerConfig from_text;
  LoadServerConfigFromString("missions_dir: m\ntable_dirs: [t]\n", "/srv/parasim/server.yaml",
                             &from_text);
  EXPECT_EQ(from_text.missions_dir, "/srv/parasim/m");
  ASSERT_EQ(from_text.table_dirs.size(), 1u);
  EXPECT_EQ(from_text.table_dirs[0], "/srv/parasim/t");
}

}  // namespace
}  // namespace parasim::app

namespace parasim::app {
namespace {

// The security map: off when empty (the shipped file); paths relative to the file; each file must
// exist and be a regular file, and errors name the key and the file.
TEST(ServerConfigTest, TheSecurityMapNamesSixFilesOrNone) {
  ServerConfig shipped;
  LoadServerConfig(kSource + "/config/server.yaml", &shipped);
  EXPECT_FALSE(shipped.security.enabled());

  const std::string dir =
      fs::path(::testing::TempDir() + "/server_config_security").lexically_normal().string();
  fs::remove_all(dir);
  fs::create_directories(dir + "/ids");
  for (const char* f : {"ca.pem", "cert.pem", "key.pem", "pca.pem", "gov.p7s", "perm.p7s"}) {
    std::ofstream(dir + "/ids/" + f) << "x";
  }
  const std::string six =
      "security:\n"
      "  identity_ca: ids/ca.pem\n"
      "  certificate: ids/cert.pem\n"
      "  private_key: ids/key.pem\n"
      "  permissions_ca: ids/pca.pem\n"
      "  governance: ids/gov.p7s\n"
      "  permissions: ids/perm.p7s\n";
  std::ofstream(dir + "/server.yaml") << six;
  ServerConfig config;
  LoadServerConfig(dir + "/server.yaml", &config);
  EXPECT_TRUE(config.security.enabled());
  EXPECT_EQ(fs::path(config.security.certificate), fs::path(dir + "/ids/cert.pem"));
  EXPECT_EQ(fs::path(config.security.permissions), fs::path(dir + "/ids/perm.p7s"));
  EXPECT_EQ(config.security.identity_crl, "");

  std::ofstream(dir + "/crl.yaml") << six << "  identity_crl: ids/nope.pem\n";
  EXPECT_EQ(ErrorOfPath(dir + "/crl.yaml"),
            dir + "/crl.yaml: security.identity_crl: '" + dir +
                "/ids/nope.pem' does not exist (scripts/make-security-demo.sh makes a demo set; "
                "docs/security.md)");
  std::ofstream(dir + "/partial.yaml") << "security:\n  certificate: ids/cert.pem\n";
  const std::string partial = ErrorOfPath(dir + "/partial.yaml");
  EXPECT_NE(partial.find("security.identity_ca: missing"), std::string::npos) << partial;
  std::string folder_yaml = six;
  folder_yaml.replace(folder_yaml.find("ids/cert.pem"), 12, "ids");
  std::ofstream(dir + "/folder.yaml") << folder_yaml;
  const std::string folder = ErrorOfPath(dir + "/folder.yaml");
  EXPECT_NE(folder.find("security.certificate: '" + dir + "/ids' is a folder"), std::string::npos)
      << folder;
  EXPECT_NE(ErrorOf("security: {password: x}\n")
                .find("security.password: unknown key; allowed: "
                      "identity_ca, certificate, private_key, "
                      "permissions_ca, governance, permissions, "
                      "identity_crl"),
            std::string::npos);
  EXPECT_NE(ErrorOf("security: on\n").find("security: expected a map of files"), std::string::npos);
  EXPECT_NE(ErrorOf("security: {certificate: ''}\n").find("security.certificate: an empty path"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("security: {}\n"), "");
}

}  // namespace
}  // namespace parasim::app
