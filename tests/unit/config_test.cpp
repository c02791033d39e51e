// Scenario loader: the shipped scenario files load and match their YAML text
// (read independently with yaml-cpp), every kind of bad input is rejected with
// one line naming file, dotted key and allowed range, and --set overrides work.

#include "config/scenario_loader.hpp"
#include "config/scenario_schema.hpp"
#include "config/scenario_writer.hpp"
#include "core/controller/controller_config.hpp"
#include "core/controller/dnn.hpp"

#include "tests/support/schema_coverage.hpp"

#include <catch2/catch.hpp>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using ptsurg::config::ScenarioError;
using ptsurg::config::load_scenario;
using ptsurg::config::parse_scenario;
using ptsurg::core::sim::Scenario;

namespace {

const fs::path kScenarioDir = fs::path(PTSURG_SOURCE_DIR) / "deploy" / "scenarios";
const fs::path kStep = kScenarioDir / "step.yaml";
/// The least a valid file needs: the struct defaults have no reference step.
const std::string kMinimal = "reference:\n  steps: [{t_s: 0, value_rad: [0, 0]}]\n";

std::vector<fs::path> scenario_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kScenarioDir))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

/// A scratch directory removed at the end of the test case.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("ptsurg_config_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter()++));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  static int& counter() {
    static int n = 0;
    return n;
  }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

/// Runs `load` and returns the ScenarioError it must throw.
ScenarioError expect_error(const std::function<void()>& load) {
  try {
    load();
  } catch (const ScenarioError& e) {
    return e;
  }
  FAIL("no ScenarioError thrown");
  throw std::logic_error("unreachable");
}

/// One line, "<file>: <key>: <reason>", with every fragment present.
void check_message(const ScenarioError& e, const std::string& file, const std::string& key,
                   const std::vector<std::string>& fragments) {
  const std::string msg = e.what();
  INFO(msg);
  CHECK(msg.find('\n') == std::string::npos);
  CHECK(e.source() == file);
  CHECK(e.key() == key);
  CHECK(msg.rfind(file + ": " + (key.empty() ? "" : key + ": "), 0) == 0);
  for (const auto& f : fragments) CHECK(msg.find(f) != std::string::npos);
}

double number(const YAML::Node& n) { return n.as<double>(); }

/// Every dotted key path of a YAML mapping (lists of mappings descend into entry 0).
void key_paths(const YAML::Node& n, const std::string& prefix, std::set<std::string>& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string k = prefix.empty() ? kv.first.as<std::string>()
                                           : prefix + "." + kv.first.as<std::string>();
      out.insert(k);
      key_paths(kv.second, k, out);
    }
  } else if (n.IsSequence() && n.size() > 0 && n[0].IsMap()) {
    for (std::size_t i = 0; i < n.size(); ++i) key_paths(n[i], prefix + "[]", out);
  }
}

using ptsurg::testing::check_table_complete;

}  // namespace

TEST_CASE("the schema table maps every member of every Config struct", "[config]") {
  using namespace ptsurg::core;
  check_table_complete<sim::Scenario>("Scenario");
  check_table_complete<sim::SimConfig>("SimConfig");
  check_table_complete<model::RobotParams>("RobotParams");
  check_table_complete<sim::Uncertainty>("Uncertainty");
  check_table_complete<sim::ReferenceStep>("ReferenceStep");
  check_table_complete<sim::ReferenceConfig>("ReferenceConfig");
  check_table_complete<channels::Profile>("Profile");
  check_table_complete<channels::ChannelsConfig>("ChannelsConfig");
  check_table_complete<timebase::TimeBaseConfig>("TimeBaseConfig");
  check_table_complete<observer::ObserverConfig>("ObserverConfig");
  check_table_complete<controller::DnnConfig>("DnnConfig");
  check_table_complete<controller::PtftcConfig>("PtftcConfig");
  check_table_complete<controller::FaultPredictorConfig>("FaultPredictorConfig");
  check_table_complete<controller::SmcConfig>("SmcConfig");
  check_table_complete<controller::PidConfig>("PidConfig");
  check_table_complete<sim::MetricsConfig>("MetricsConfig");
}

TEST_CASE("every deploy/scenarios file loads and matches its YAML text", "[config]") {
  const auto files = scenario_files();
  REQUIRE(!files.empty());
  for (const auto& file : files) {
    INFO(file.string());
    Scenario s;
    REQUIRE_NOTHROW(s = load_scenario(file.string()));
    const YAML::Node y = YAML::LoadFile(file.string());
    if (y["name"]) CHECK(s.name == y["name"].as<std::string>());
    if (y["sim"] && y["sim"]["dt_s"]) CHECK(s.sim.dt_s == number(y["sim"]["dt_s"]));
    if (y["sim"] && y["sim"]["duration_s"])
      CHECK(s.sim.duration_s == number(y["sim"]["duration_s"]));
    if (y["channels"] && y["channels"]["u_max_nm"])
      for (int i = 0; i < 2; ++i)
        CHECK(s.channels.u_max_nm(i) == number(y["channels"]["u_max_nm"][i]));
    if (y["observer"] && y["observer"]["timebase"] && y["observer"]["timebase"]["tp_s"])
      CHECK(s.observer.timebase.tp_s == number(y["observer"]["timebase"]["tp_s"]));
    if (y["reference"] && y["reference"]["steps"]) {
      const YAML::Node steps = y["reference"]["steps"];
      REQUIRE(s.reference.steps.size() == steps.size());
      for (std::size_t k = 0; k < steps.size(); ++k) {
        CHECK(s.reference.steps[k].t_s == number(steps[k]["t_s"]));
        for (int i = 0; i < 2; ++i)
          CHECK(s.reference.steps[k].value_rad(i) == number(steps[k]["value_rad"][i]));
      }
    }
    const YAML::Node ctrl = y["controller"];
    if (ctrl && ctrl["kind"])
      CHECK(ptsurg::core::controller::to_string(s.controller) == ctrl["kind"].as<std::string>());
    if (ctrl && ctrl["ptftc"] && ctrl["ptftc"]["a_m"])
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
          CHECK(s.ptftc.a_m(r, c) == number(ctrl["ptftc"]["a_m"][r][c]));
    if (ctrl && ctrl["ptftc"] && ctrl["ptftc"]["a_r"])
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c)
          CHECK(s.ptftc.a_r(r, c) == number(ctrl["ptftc"]["a_r"][r][c]));
  }
}

TEST_CASE("step.yaml is section 4.2 with every key written out", "[config]") {
  const Scenario s = load_scenario(kStep.string());
  CHECK(s.sim.duration_s == 30.0);
  CHECK(s.sim.dt_s == 0.001);
  REQUIRE(s.reference.kind == ptsurg::core::sim::ReferenceConfig::Kind::kSteps);
  REQUIRE(s.reference.steps.size() == 3);
  const double tol = 1e-15;  // the file spells π/8, π/2, π/4 to 17 digits
  const double expected[3][2] = {{0.0, M_PI / 8}, {10.0, M_PI / 2}, {20.0, M_PI / 4}};
  for (int k = 0; k < 3; ++k) {
    CHECK(s.reference.steps[k].t_s == expected[k][0]);
    for (int i = 0; i < 2; ++i)
      CHECK(std::abs(s.reference.steps[k].value_rad(i) - expected[k][1]) < tol);
  }
  // (Gains are tuned in the file; the test above compares them with its text.)

  // The file spells out the same key set as the full dump of the schema.
  std::set<std::string> in_file, in_schema;
  key_paths(YAML::LoadFile(kStep.string()), "", in_file);
  key_paths(YAML::Load(ptsurg::config::dump_scenario(s)), "", in_schema);
  std::vector<std::string> missing;
  for (const auto& k : in_schema)
    if (!in_file.count(k)) missing.push_back(k);
  INFO("keys missing from step.yaml: " << Catch::Detail::stringify(missing));
  CHECK(missing.empty());
}

TEST_CASE("dump_scenario round-trips exactly", "[config]") {
  const Scenario a = load_scenario(kStep.string(), {"observer.timebase.tp_s=0.2",
                                                    "channels.input_delay_s[0].offset=0.2",
                                                    "channels.input_delay_s[0].amplitude=0.15",
                                                    "controller.ptftc.dnn.seed=99",
                                                    "description=\"with: colon and \\\"quotes\\\"\""});
  const std::string text = ptsurg::config::dump_scenario(a);
  const Scenario b = parse_scenario(text, "dump.yaml");
  CHECK(ptsurg::config::dump_scenario(b) == text);
  CHECK(b.observer.timebase.tp_s == 0.2);
  CHECK(b.channels.input_delay_s[0].offset == 0.2);
  CHECK(std::isinf(b.channels.input_delay_s[0].until_s));
  CHECK(b.ptftc.dnn.seed == 99u);
  CHECK(b.description == a.description);
  CHECK(b.ptftc.a_m == a.ptftc.a_m);
  CHECK(b.ptftc.a_r == a.ptftc.a_r);
}

TEST_CASE("the loader's enum names agree with core's", "[config]") {
  using namespace ptsurg::core::controller;
  const auto names = ptsurg::config::controller_names();
  REQUIRE(names.size() == 3);
  for (const auto& n : names) {
    CHECK(to_string(controller_kind_from_string("k", n)) == n);
    const Scenario s = load_scenario(kStep.string(), {"controller.kind=" + n});
    CHECK(to_string(s.controller) == n);
  }
  for (const auto a : {Activation::kTanh, Activation::kLogistic, Activation::kLinear}) {
    const Scenario s = load_scenario(
        kStep.string(), {"controller.ptftc.dnn.activations=[" + to_string(a) + ", tanh, tanh, tanh]"});
    CHECK(s.ptftc.dnn.activations.front() == a);
  }
}

TEST_CASE("overrides (--set) change the value", "[config]") {
  const std::string f = kStep.string();
  const Scenario base = load_scenario(f);
  SECTION("scalar") {
    const Scenario s = load_scenario(f, {"observer.timebase.tp_s=0.2"});
    CHECK(s.observer.timebase.tp_s == 0.2);
    CHECK(s.observer.timebase.exponent == base.observer.timebase.exponent);
  }
  SECTION("flow sequence") {
    const Scenario s = load_scenario(f, {"channels.u_max_nm=[5,5]"});
    CHECK(s.channels.u_max_nm(0) == 5.0);
    CHECK(s.channels.u_max_nm(1) == 5.0);
  }
  SECTION("enum") {
    CHECK(load_scenario(f, {"controller.kind=smc"}).controller ==
          ptsurg::core::controller::ControllerKind::kSmc);
    CHECK(load_scenario(f, {"controller.ptftc.timebase.after_window=release"}).ptftc.timebase
              .after_window == ptsurg::core::timebase::AfterWindow::kRelease);
  }
  SECTION("list entry by index, both spellings") {
    const Scenario s = load_scenario(f, {"reference.steps.1.t_s=12", "reference.steps[2].value_rad=[0.5, 0.6]",
                                         "channels.u_max_nm.1=7"});
    CHECK(s.reference.steps[1].t_s == 12.0);
    CHECK(s.reference.steps[2].value_rad(1) == 0.6);
    CHECK(s.channels.u_max_nm(1) == 7.0);
    CHECK(s.channels.u_max_nm(0) == base.channels.u_max_nm(0));
  }
  SECTION("a mapping merges, later overrides win") {
    const Scenario s = load_scenario(
        f, {"observer.timebase={tp_s: 0.3, k_rho: 1.5}", "observer.timebase.tp_s=0.4"});
    CHECK(s.observer.timebase.tp_s == 0.4);
    CHECK(s.observer.timebase.k_rho == 1.5);
    CHECK(s.observer.timebase.exponent == base.observer.timebase.exponent);
  }
  SECTION("a list replaces, entries start from defaults") {
    const Scenario s = load_scenario(
        f, {"reference.steps=[{t_s: 0, value_rad: [0.1, 0.2]}, {t_s: 5, value_rad: [0.3, 0.4]}]",
            "channels.actuator_fault_nm=[{onset_s: 20, offset: 0.2}, {}]"});
    REQUIRE(s.reference.steps.size() == 2);
    CHECK(s.reference.steps[1].value_rad(0) == 0.3);
    CHECK(s.channels.actuator_fault_nm[0].onset_s == 20.0);
    CHECK(s.channels.actuator_fault_nm[0].offset == 0.2);
    CHECK(std::isinf(s.channels.actuator_fault_nm[0].until_s));
    CHECK(s.channels.actuator_fault_nm[1].offset == 0.0);
  }
  SECTION("until_s may be .inf or finite") {
    CHECK(load_scenario(f, {"channels.sensor_fault_rad[0].until_s=25"}).channels.sensor_fault_rad[0]
              .until_s == 25.0);
    CHECK(std::isinf(load_scenario(f, {"channels.sensor_fault_rad[0].until_s=.inf"})
                         .channels.sensor_fault_rad[0]
                         .until_s));
  }
}

TEST_CASE("keys left out keep the struct defaults", "[config]") {
  TempDir tmp;
  const Scenario s = load_scenario(tmp.write("min.yaml", kMinimal));
  CHECK(s.sim.dt_s == Scenario{}.sim.dt_s);
  CHECK(s.observer.timebase.tp_s == Scenario{}.observer.timebase.tp_s);
}

TEST_CASE("bad scenario files are rejected with file, key and allowed range", "[config]") {
  TempDir tmp;
  const auto load_text = [&](const std::string& name, const std::string& text) {
    const std::string path = tmp.write(name, kMinimal + text);
    return std::make_pair(path, expect_error([&] { load_scenario(path); }));
  };

  SECTION("unknown key at top level") {
    auto [path, e] = load_text("a.yaml", "name: x\nsimm: {}\n");
    check_message(e, path, "simm", {"unknown key", "allowed at top level", "sim,", "observer", "line 4"});
  }
  SECTION("unknown key nested") {
    auto [path, e] = load_text("a.yaml", "observer:\n  timebase:\n    tp: 1\n");
    check_message(e, path, "observer.timebase.tp",
                  {"unknown key", "tp_s, k_rho, exponent, rho_max, after_window", "line 5"});
  }
  SECTION("unknown key inside a list entry") {
    auto [path, e] = load_text("a.yaml", "channels:\n  input_delay_s: [{offset: 0.1}, {ofset: 0.1}]\n");
    check_message(e, path, "channels.input_delay_s[1].ofset", {"unknown key", "onset_s, until_s"});
  }
  SECTION("unknown key under controller") {
    auto [path, e] = load_text("a.yaml", "controller:\n  kind: pid\n  ptfc: {}\n");
    check_message(e, path, "controller.ptfc", {"kind, ptftc, smc, pid"});
  }
  SECTION("string where a number is expected") {
    auto [path, e] = load_text("a.yaml", "sim:\n  dt_s: fast\n");
    check_message(e, path, "sim.dt_s", {"expected a number", "\"fast\"", "line 4"});
  }
  SECTION("quoted number") {
    auto [path, e] = load_text("a.yaml", "sim:\n  dt_s: \"0.001\"\n");
    check_message(e, path, "sim.dt_s", {"expected a number", "quoted string"});
  }
  SECTION("bool expected") {
    auto [path, e] = load_text("a.yaml", "observer:\n  nominal_model: 2\n");
    check_message(e, path, "observer.nominal_model", {"expected true or false"});
  }
  SECTION("integer expected") {
    auto [path, e] = load_text("a.yaml", "sim:\n  plant_substeps: 2.5\n");
    check_message(e, path, "sim.plant_substeps", {"expected an integer"});
  }
  SECTION("list of wrong length") {
    auto [path, e] = load_text("a.yaml", "channels:\n  u_max_nm: [5, 5, 5]\n");
    check_message(e, path, "channels.u_max_nm", {"expected a list of 2 numbers", "got a list of 3"});
  }
  SECTION("matrix row of wrong length") {
    auto [path, e] = load_text("a.yaml", "controller:\n  ptftc:\n    m_gain: [[1, 2], [3]]\n");
    check_message(e, path, "controller.ptftc.m_gain[1]", {"2x2 matrix", "got a list of 1"});
  }
  SECTION("scalar where a mapping is expected") {
    auto [path, e] = load_text("a.yaml", "observer: 3\n");
    check_message(e, path, "observer", {"expected a mapping"});
  }
  SECTION("unknown enum value") {
    auto [path, e] = load_text("a.yaml", "controller:\n  kind: lqr\n");
    check_message(e, path, "controller.kind", {"ptftc, smc, pid", "\"lqr\""});
  }
  SECTION("T_p <= 0") {
    auto [path, e] = load_text("a.yaml", "observer:\n  timebase:\n    tp_s: 0\n");
    check_message(e, path, "observer.timebase.tp_s", {"> 0"});
  }
  SECTION("controller T_p <= 0") {
    auto [path, e] = load_text("a.yaml", "controller:\n  ptftc:\n    timebase: {tp_s: -1}\n");
    check_message(e, path, "controller.ptftc.timebase.tp_s", {"> 0"});
  }
  SECTION("exponent < 2") {
    auto [path, e] = load_text("a.yaml", "observer:\n  timebase:\n    exponent: 1.5\n");
    check_message(e, path, "observer.timebase.exponent", {">= 2"});
  }
  SECTION("u_max <= 0") {
    auto [path, e] = load_text("a.yaml", "channels:\n  u_max_nm: [12, 0]\n");
    check_message(e, path, "channels.u_max_nm[1]", {"> 0"});
  }
  SECTION("NaN") {
    auto [path, e] = load_text("a.yaml", "sim:\n  duration_s: .nan\n");
    check_message(e, path, "sim.duration_s", {"must be a finite number", ".nan"});
  }
  SECTION("infinity where not allowed") {
    auto [path, e] = load_text("a.yaml", "channels:\n  disturbance_nm: [{amplitude: .inf}, {}]\n");
    check_message(e, path, "channels.disturbance_nm[0].amplitude", {"must be a finite number"});
  }
  SECTION("negative delay") {
    auto [path, e] = load_text("a.yaml", "channels:\n  output_delay_s: [{offset: -0.1}, {}]\n");
    CHECK(e.key().rfind("channels.output_delay_s[0]", 0) == 0);
    check_message(e, path, e.key(), {"negative"});
  }
  SECTION("duplicate key") {
    auto [path, e] = load_text("a.yaml", "sim:\n  dt_s: 0.001\n  dt_s: 0.002\n");
    check_message(e, path, "sim.dt_s", {"duplicate key", "line 5"});
  }
  SECTION("malformed YAML reports line and column") {
    auto [path, e] = load_text("a.yaml", "sim:\n  dt_s: [0.001\nname: x\n");
    check_message(e, path, "", {"malformed YAML", "line ", "column "});
  }
  SECTION("top level is not a mapping") {
    const std::string path = tmp.write("a.yaml", "- 1\n- 2\n");
    check_message(expect_error([&] { load_scenario(path); }), path, "", {"must be a mapping"});
  }
  SECTION("empty file") {
    const std::string path = tmp.write("a.yaml", "");
    check_message(expect_error([&] { load_scenario(path); }), path, "",
                  {"must be a mapping", "empty"});
  }
  SECTION("missing file") {
    const std::string path = (tmp.path / "nope.yaml").string();
    check_message(expect_error([&] { load_scenario(path); }), path, "",
                  {"cannot open", "No such file"});
  }
}

TEST_CASE("bad --set overrides are rejected naming the key and --set", "[config]") {
  const std::string f = kStep.string();
  const auto bad = [&](const std::string& o) { return expect_error([&] { load_scenario(f, {o}); }); };

  SECTION("unknown key") {
    check_message(bad("observer.tp_s=0.2"), f, "observer.tp_s",
                  {"unknown key", "timebase, y_gain", "--set observer.tp_s=0.2"});
    check_message(bad("simulation.dt_s=1"), f, "simulation", {"unknown key", "--set"});
    check_message(bad("sim.dt_s.x=1"), f, "sim.dt_s.x", {"unknown key", "--set"});
    check_message(bad("channels.u_max_nm[2]=1"), f, "channels.u_max_nm[2]", {"[0, 1]", "--set"});
  }
  SECTION("unparsable value") {
    check_message(bad("channels.u_max_nm=[5,5"), f, "channels.u_max_nm", {"cannot parse", "--set"});
    check_message(bad("sim.dt_s=abc"), f, "sim.dt_s", {"expected a number", "--set sim.dt_s=abc"});
    check_message(bad("sim.dt_s="), f, "sim.dt_s", {"expected a number", "null"});
  }
  SECTION("no '='") { check_message(bad("sim.dt_s"), f, "", {"key=value", "--set"}); }
  SECTION("malformed key") { check_message(bad("sim..dt_s=1"), f, "sim..dt_s", {"malformed key"}); }
  SECTION("out of range values name --set") {
    check_message(bad("observer.timebase.tp_s=0"), f, "observer.timebase.tp_s",
                  {"> 0", "--set observer.timebase.tp_s=0"});
    check_message(bad("observer.timebase.exponent=1.5"), f, "observer.timebase.exponent",
                  {">= 2", "--set"});
    check_message(bad("channels.u_max_nm=[0,5]"), f, "channels.u_max_nm[0]", {"> 0", "--set"});
    check_message(bad("observer.timebase.tp_s=.nan"), f, "observer.timebase.tp_s",
                  {"finite", "--set"});
    check_message(bad("controller.kind=foo"), f, "controller.kind", {"ptftc, smc, pid", "--set"});
    const ScenarioError e = bad("channels.input_delay_s[0].offset=-0.5");
    CHECK(e.key().rfind("channels.input_delay_s[0]", 0) == 0);
    check_message(e, f, e.key(), {"negative", "--set"});
  }
}
