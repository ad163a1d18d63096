// Requirement (issue 2, docs/architecture.md "The registry"): every plugin defined in the source tree is listed in its
// folder's register.cpp and so reaches the registry; its file is named after it; every parameter
// has a doc and a unit; duplicate names are rejected naming both source files.

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "vibroheap/app/plugins.hpp"
#include "vibroheap/analysis/analysis.hpp"
#include "vibroheap/config/study_file.hpp"
#include "vibroheap/continuum/initial_profile.hpp"
#include "vibroheap/terrain/initial_terrain.hpp"
#include "vibroheap/continuum/transport_law.hpp"
#include "vibroheap/dem/contact_law.hpp"
#include "vibroheap/dem/measurement.hpp"
#include "vibroheap/excitation/excitation.hpp"
#include "vibroheap/fitting/fitting_model.hpp"
#include "vibroheap/study/study.hpp"

namespace vibroheap {
namespace {

struct Defined {
  std::string kind, name, file;
};

// Every `VIBROHEAP_PLUGIN(kind, name)` that opens a definition in the checkout.
std::vector<Defined> plugins_defined_in_sources() {
  const std::filesystem::path root = VIBROHEAP_SOURCE_DIR;
  const std::regex def(R"(^VIBROHEAP_PLUGIN\((\w+),\s*(\w+)\))");
  std::vector<Defined> out;
  for (const char* folder : {"framework", "contact_laws", "transport_laws", "fitting", "studies"}) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(root / folder)) {
      if (e.path().extension() != ".cpp") continue;
      std::ifstream in(e.path());
      for (std::string line; std::getline(in, line);) {
        std::smatch m;
        if (std::regex_search(line, m, def))
          out.push_back({m[1], m[2], std::filesystem::relative(e.path(), root).string()});
      }
    }
  }
  return out;
}

TEST(RegistryContract, EveryDefinedPluginIsRegistered) {
  const Registry registry = make_registry();
  const auto defined = plugins_defined_in_sources();
  ASSERT_FALSE(defined.empty()) << "no plugin definitions found under " << VIBROHEAP_SOURCE_DIR;
  for (const auto& d : defined) {
    const auto kind = parse_kind(d.kind);
    ASSERT_TRUE(kind) << d.file << ": VIBROHEAP_PLUGIN names unknown kind '" << d.kind << "'";
    const PluginInfo* info = registry.find(*kind, d.name);
    EXPECT_TRUE(info) << d.file << " defines " << d.kind << " '" << d.name << "' but does not reach the registry: add the line\n"
                      << "  VIBROHEAP_REGISTER(" << d.kind << ", " << d.name << ");\nto "
                      << (std::filesystem::path(d.file).parent_path().filename() == std::filesystem::path(d.name)
                              ? std::filesystem::path(d.file).parent_path().parent_path()
                              : std::filesystem::path(d.file).parent_path()).string()
                      << "/register.cpp";
    if (info) {
      EXPECT_EQ(info->source_file, d.file) << "the registered source file must be the defining file";
    }
  }
}

TEST(RegistryContract, EveryRegisteredPluginIsDefinedInAFileOfItsName) {
  const Registry registry = make_registry();
  std::set<std::string> defined;
  for (const auto& d : plugins_defined_in_sources()) defined.insert(d.kind + "/" + d.name);
  for (PluginKind k : kAllPluginKinds) {
    for (const PluginInfo* info : registry.list(k)) {
      EXPECT_TRUE(defined.count(kind_name(k) + "/" + info->name)) << info->name;
      EXPECT_EQ(std::filesystem::path(info->source_file).stem().string(), info->name)
          << "file name = registered name (docs/writing-plugins.md)";
    }
  }
}

TEST(RegistryContract, EveryPluginAndParameterIsDocumentedWithAUnit) {
  const Registry registry = make_registry();
  for (PluginKind k : kAllPluginKinds) {
    for (const PluginInfo* info : registry.list(k)) {
      const std::string who = kind_name(k) + "/" + info->name;
      EXPECT_FALSE(info->summary.empty()) << who;
      EXPECT_FALSE(info->doc.empty()) << who;
      std::set<std::string> seen;
      for (const ParameterSpec& p : info->parameters.specs()) {
        EXPECT_TRUE(seen.insert(p.name).second) << who << " declares '" << p.name << "' twice";
        EXPECT_FALSE(p.doc.empty()) << who << "." << p.name << " has no doc";
        EXPECT_FALSE(p.unit.empty()) << who << "." << p.name << " has no unit (use \"1\" for dimensionless)";
        EXPECT_NE(p.name, "type") << who << ": 'type' is reserved for the plugin name";
        if (p.default_value && p.type == ParamType::kReal) {
          EXPECT_TRUE(p.range.contains(std::get<double>(*p.default_value)))
              << who << "." << p.name << " default violates its own constraint " << p.range.str(p.name);
        }
        if (p.type == ParamType::kPlugin && !p.default_plugin.empty()) {
          EXPECT_TRUE(registry.find(p.plugin_kind, p.default_plugin))
              << who << "." << p.name << " defaults to unknown plugin '" << p.default_plugin << "'";
        }
      }
    }
  }
}

TEST(RegistryContract, NoRealParameterOfAnyPluginAcceptsInfinityOrNan) {
  // Issue 13: `inf` passed every constraint. Every real parameter of every plugin is finite unless
  // its schema says that infinity means something (allow_infinite); NaN never is a value.
  const Registry registry = make_registry();
  int checked = 0;
  for (PluginKind kind : kAllPluginKinds)
    for (const PluginInfo* info : registry.list(kind))
      for (const ParameterSpec& spec : info->parameters.specs()) {
        if (spec.type != ParamType::kReal && spec.type != ParamType::kRealList) continue;
        for (const std::string bad : {"inf", "-inf", "nan"}) {
          const std::string value = spec.type == ParamType::kReal ? bad : "[" + bad + "]";
          StudyFile file = parse_study_text("type = \"" + info->name + "\"\n" + spec.name + " = " + value + "\n", "t.toml");
          Diagnostics out;
          resolve_plugin(file.root, kind, "", registry, out);
          const std::string text = out.str();
          const bool refused = text.find(spec.name + " = " + bad + " is not a finite number") != std::string::npos ||
                               text.find(spec.name + " = nan is not a number") != std::string::npos;
          EXPECT_TRUE(refused || (spec.infinite_allowed && bad != "nan"))
              << kind_name(kind) << "/" << info->name << "." << spec.name << " = " << value << " was not refused:\n" << text;
          ++checked;
        }
      }
  EXPECT_GT(checked, 100);
}

TEST(RegistryContract, EveryStudyHasTheMasterSeed) {
  const Registry registry = make_registry();
  for (const PluginInfo* info : registry.list(PluginKind::kStudy))
    EXPECT_TRUE(info->parameters.find("seed")) << "study '" << info->name << "' must start from study_schema()";
}

struct Dummy {
  static constexpr PluginKind kKind = PluginKind::kExcitation;
};

TEST(RegistryContract, DuplicateNamesAreRejectedNamingBothFiles) {
  Registry registry;
  auto factory = Factory<Dummy>([](const ParameterSet&, const PluginContext&) { return std::make_unique<Dummy>(); });
  registry.add<Dummy>(PluginInfo{.name = "twin", .summary = "s", .doc = "d", .source_file = "a/twin.cpp", .parameters = {}}, factory);
  try {
    registry.add<Dummy>(PluginInfo{.name = "twin", .summary = "s", .doc = "d", .source_file = "b/twin.cpp", .parameters = {}}, factory);
    FAIL() << "a duplicate name was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "duplicate excitation 'twin': registered by a/twin.cpp and by b/twin.cpp; rename one of them");
    EXPECT_EQ(e.category(), ErrorCategory::kUsage);
  }
}

TEST(RegistryContract, ATestCanBuildARegistryWithOnlyThePluginsItNeeds) {
  Registry registry;
  register_excitations(registry);
  // The test needs these; other excitations may exist (a new plugin must not break this test).
  for (const char* name : {"random_acoustic", "seismic_decay", "sinusoidal"})
    EXPECT_TRUE(registry.find(PluginKind::kExcitation, name)) << name;
  EXPECT_TRUE(registry.names(PluginKind::kStudy).empty());
}

TEST(RegistryContract, AUnitOutsideTheVocabularyIsRefusedWhenThePluginRegisters) {
  // Issue 17: "mm2/s" converts nothing; a plugin declaring it fails as soon as it registers.
  Registry registry;
  Schema s;
  s.real("diffusivity", "mm2/s", "K_d").defaults(1.0);
  try {
    registry.add<Dummy>(PluginInfo{.name = "creep", .summary = "s", .doc = "d", .source_file = "transport_laws/creep.cpp",
                                   .parameters = std::move(s)},
                        Factory<Dummy>([](const ParameterSet&, const PluginContext&) { return std::make_unique<Dummy>(); }));
    FAIL() << "an unknown unit was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.substr(0, what.find('\n')),
              "excitation 'creep' (transport_laws/creep.cpp): parameter 'diffusivity' has unit 'mm2/s', which is not in the unit "
              "vocabulary; did you mean 'mm^2/s'?");
  }
}

TEST(RegistryContract, ValuesConvertToSiThroughTheirUnitAndRealRefusesAScaledUnit) {
  const Registry registry = make_registry();
  const StudyFile f = parse_study_text("type = \"sinusoidal\"\namplitude = 0.05\nfrequency = 100\n", "e.toml");
  Diagnostics d;
  const ParameterSet p = resolve_plugin(f.root, PluginKind::kExcitation, "excitation", registry, d);
  ASSERT_TRUE(d.empty());
  EXPECT_DOUBLE_EQ(p.si("amplitude"), 0.05e-3);
  EXPECT_DOUBLE_EQ(p.si("frequency"), 100.0);
  EXPECT_DOUBLE_EQ(p.real("frequency"), 100.0);  // Hz: factor 1
  EXPECT_EQ(p.shown("amplitude"), "0.05 mm");
  try {
    p.real("amplitude");
    FAIL() << "real() returned a value in mm";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "internal: 'excitation.amplitude' of excitation 'sinusoidal' is in mm: read it in SI with si(), not real()");
  }
}

TEST(RegistryContract, DescribeShowsEveryParametersUnit) {
  const Registry registry = make_registry();
  const auto out = std::filesystem::temp_directory_path() / ("vibroheap_describe_" + std::to_string(::getpid()) + ".txt");
  for (PluginKind k : kAllPluginKinds)
    for (const PluginInfo* info : registry.list(k)) {
      const std::string cmd = "'" VIBROHEAP_BINARY "' describe " + kind_name(k) + "/" + info->name + " > '" + out.string() + "'";
      ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
      std::ifstream in(out);
      std::stringstream text;
      text << in.rdbuf();
      for (const ParameterSpec& p : info->parameters.specs()) {
        if (p.type == ParamType::kPlugin || p.type == ParamType::kPluginList) continue;
        std::istringstream lines(text.str());
        bool found = false;
        for (std::string line; std::getline(lines, line);) {
          std::istringstream words(line);
          std::string name;
          words >> name;
          if (name == p.name) found = line.find(" " + p.unit + " ") != std::string::npos;
          if (found) break;
        }
        EXPECT_TRUE(found) << kind_name(k) << "/" << info->name << ": describe does not show " << p.name << " [" << p.unit << "]";
      }
    }
  std::filesystem::remove(out);
}

TEST(RegistryContract, EveryPluginBuildsFromItsDefaults) {
  // A factory that reads a key its schema does not declare (p.real("coeficient")) or a scaled unit
  // with real() fails here, not in a user's run. Required keys get the values below.
  const auto profile = std::filesystem::temp_directory_path() / ("vibroheap_profile_" + std::to_string(::getpid()) + ".csv");
  std::ofstream(profile) << "r,h\n0,5\n20,2\n40,1\n";
  const auto grid = std::filesystem::temp_directory_path() / ("vibroheap_grid_" + std::to_string(::getpid()) + ".asc");
  std::ofstream(grid) << "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6\n";
  const std::map<std::string, std::string> required{
      {"initial_profile/profile_file", "file = \"" + profile.string() + "\"\n"},
      {"initial_terrain/grid_file", "file = \"" + grid.string() + "\"\n"},
      {"fitting_model/exponential_profile", "height = 10.0\n"},
      {"study/excitation_trace", "end_time = 0.01\n"},
      {"excitation/random_acoustic", "gamma_rms = 2.0\n"},
      {"study/fit_lab_data", "file = \"" VIBROHEAP_SOURCE_DIR "/studies/fit_lab_data/sample_profiles.csv\"\n"}};
  const Registry registry = make_registry();
  for (PluginKind k : kAllPluginKinds)
    for (const PluginInfo* info : registry.list(k)) {
      const std::string who = kind_name(k) + "/" + info->name;
      const std::string extra = required.count(who) ? required.at(who) : "";
      const StudyFile f = parse_study_text("type = \"" + info->name + "\"\n" + extra, who + ".toml");
      Diagnostics d;
      const ParameterSet p = resolve_plugin(f.root, k, k == PluginKind::kStudy ? "" : "x", registry, d);
      ASSERT_TRUE(d.empty()) << who << " does not resolve from its defaults" << (extra.empty() ? "" : " and " + extra) << ":\n"
                             << d.str();
      try {
        switch (k) {
          case PluginKind::kContactLaw: registry.create<dem::ContactLaw>(p, 1); break;
          case PluginKind::kExcitation: registry.create<Excitation>(p, 1); break;
          case PluginKind::kInitialProfile: registry.create<InitialProfile>(p, 1); break;
          case PluginKind::kInitialTerrain: registry.create<InitialTerrain>(p, 1)->make(); break;
          case PluginKind::kTransportLaw: registry.create<TransportModel>(p, 1); break;
          case PluginKind::kAnalysis: registry.create<Analysis>(p, 1); break;
          case PluginKind::kFittingModel: registry.create<FittingModel>(p, 1); break;
          case PluginKind::kMeasurement: registry.create<Measurement>(p, 1); break;
          case PluginKind::kStudy: registry.create<Study>(p, 1); break;
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << who << " does not build from its defaults: " << e.what();
      }
    }
  std::filesystem::remove(profile);
}

// Requirement (issue 36): docs/ensembles.md's rule for an excitation's derived v_vib holds for every
// registered excitation, and its table lists each of them (it once missed square_wave).
TEST(RegistryContract, EveryExcitationsDerivedVibrationVelocityIsDocumented) {
  std::ifstream doc(VIBROHEAP_SOURCE_DIR "/docs/ensembles.md");
  const std::string text{std::istreambuf_iterator<char>(doc), {}};
  const Registry registry = make_registry();
  for (const std::string& name : registry.names(PluginKind::kExcitation)) {
    EXPECT_NE(text.find("| `" + name + "` |"), std::string::npos) << "docs/ensembles.md has no v_vib(0) row for excitation " << name;
    const std::string extra = name == "random_acoustic" ? "gamma_rms = 2.0\n" : "";
    const StudyFile f = parse_study_text("type = \"" + name + "\"\n" + extra, name + ".toml");
    Diagnostics d;
    const ParameterSet p = resolve_plugin(f.root, PluginKind::kExcitation, "x", registry, d);
    ASSERT_TRUE(d.empty()) << d.str();
    const auto e = registry.create<Excitation>(p, 1);
    const auto derived = Excitation::derived_values(*e);
    ASSERT_EQ(derived.size(), 1u);
    const double v = std::get<double>(derived[0].value);
    EXPECT_EQ(v, e->vibration_velocity(0.0)) << name;
    EXPECT_TRUE(std::isfinite(v) && v > 0) << name << ": v_vib(0) = " << v;
  }
}

}  // namespace
}  // namespace vibroheap
