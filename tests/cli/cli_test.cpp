// Requirement (issue 2, docs/errors.md): the `vibroheap` CLI reports bad input with
// exact, located texts and a suggestion, exits with the documented code, and leaves no output
// file behind; a valid study writes run.h5 (readable by h5dump and h5py) and its PNG.

#include "cli_fixture.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using vibroheap::testing::Cli;
using vibroheap::testing::Result;
using vibroheap::testing::slurp;
namespace fs = std::filesystem;

const char* const kSinusoidalNote = "  in excitation 'sinusoidal' (framework/excitations/sinusoidal.cpp)\n";

TEST_F(Cli, MisspelledKey) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\n\n[excitation]\ntype = \"sinusoidal\"\namplitud = 0.04\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string("error: s.toml:6:1: unknown key 'excitation.amplitud' in excitation 'sinusoidal'; "
                               "did you mean 'amplitude'?\n"
                               "  valid keys: amplitude, frequency, ramp_time, gravity\n") +
                       kSinusoidalNote);
  expect_no_output();
}

TEST_F(Cli, UnknownPlugin) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\n\n[excitation]\ntype = \"sinusoidl\"\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  // The list of excitations grows with every new plugin: check the message and that it names them.
  const std::string first = r.err.substr(0, r.err.find('\n'));
  EXPECT_EQ(first, "error: s.toml:5:8: unknown excitation 'sinusoidl'; did you mean 'sinusoidal'?");
  EXPECT_NE(r.err.find("\n  available: "), std::string::npos) << r.err;
  for (const char* name : {"random_acoustic", "seismic_decay", "sinusoidal"}) EXPECT_NE(r.err.find(name), std::string::npos) << name;
  expect_no_output();
}

TEST_F(Cli, UnknownStudyType) {
  write("s.toml", "type = \"excitation_trac\"\n");
  const Result r = run("validate s.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "error: s.toml:1:8: unknown study 'excitation_trac'; did you mean 'excitation_trace'?");
}

TEST_F(Cli, OutOfRangeValue) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\n\n[excitation]\ntype = \"sinusoidal\"\namplitude = -0.04\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string("error: s.toml:6:13: excitation.amplitude = -0.04 violates amplitude > 0\n") +
                       kSinusoidalNote + "  doc: A: displacement amplitude of the plate [mm]\n");
  expect_no_output();
}

TEST_F(Cli, WrongType) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\n\n[excitation]\ntype = \"sinusoidal\"\nfrequency = \"200\"\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string("error: s.toml:6:13: excitation.frequency: expected a number (Hz), got string \"200\"\n") +
                       kSinusoidalNote + "  doc: f: vibration frequency\n");
  expect_no_output();
}

TEST_F(Cli, MissingRequiredKey) {
  write("s.toml", "type = \"excitation_trace\"\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err,
            "error: s.toml:1:1: missing required key 'end_time' (real, s): last sample (no default: 50 ms suits a "
            "200 Hz plate, minutes an asteroid)\n"
            "  in study 'excitation_trace' (studies/excitation_trace/excitation_trace.cpp)\n"
            "  add: end_time = <a number (s)>\n");
  expect_no_output();
}

TEST_F(Cli, FileThatDoesNotExist) {
  write("stduy.toml", "type = \"excitation_trace\"\n");
  const Result r = run("run study.toml --out out");
  EXPECT_EQ(r.code, 5);
  EXPECT_EQ(r.err,
            "error: cannot open study file 'study.toml': no such file\n"
            "  did you mean 'stduy.toml'?\n"
            "  hint: the shipped studies are studies/<name>/study.toml; `vibroheap list study` names them\n");
  expect_no_output();
}

TEST_F(Cli, TomlSyntaxError) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01 0.02\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "error: s.toml:2:17: TOML syntax error: invalid line format");
  // toml11's caret block follows: the line, and what was expected at the caret.
  EXPECT_NE(r.err.find("   2 | end_time = 0.01 0.02\n     |                 ^--- expected newline, but got '0'."),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("hint: TOML reference at https://toml.io"), std::string::npos) << r.err;
  expect_no_output();
}

TEST_F(Cli, AllErrorsAtOnce) {
  write("s.toml", "type = \"excitation_trace\"\nend_tim = 0.01\n[excitation]\nfrequency = 0\n");
  const Result r = run("validate s.toml");
  EXPECT_EQ(r.code, 2);
  std::size_t blocks = 0;
  for (std::size_t at = r.err.find("error: "); at != std::string::npos; at = r.err.find("error: ", at + 1)) ++blocks;
  EXPECT_EQ(blocks, 3u) << r.err;  // missing end_time, unknown end_tim, frequency = 0
}

TEST_F(Cli, RestitutionAndNormalDampingAreExclusive) {
  write("s.toml", "type = \"dem_heap\"\n[contact]\ntype = \"linear_spring_dashpot\"\nnormal_damping = 10.0\nrestitution = 0.7\n");
  const Result r = run("validate s.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "error: s.toml:5:15: contact.restitution = 0.7: sets normal_damping by (4.10)–(4.11); give one of the two")
      << r.err;
  EXPECT_NE(r.err.find("normal_damping is given at s.toml:4"), std::string::npos) << r.err;
  write("t.toml", "type = \"dem_heap\"\n[contact]\ntype = \"linear_spring_dashpot\"\nrestitution = 0.7\n");
  EXPECT_EQ(run("validate t.toml").code, 0);
}

TEST_F(Cli, PhysicsValidationErrorHasItsOwnExitCode) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\nsample_rate = 300.0\n");
  const Result r = run("run s.toml --out out");
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "error: s.toml:3:15: sample_rate = 300.0: cannot resolve the excitation: it contains 200.0 Hz and needs "
            "sample_rate >= 2 × that (Nyquist); 50 × is the default");
  expect_no_output();
}

TEST_F(Cli, BadOverrideIsLocatedAtTheCommandLine) {
  write("s.toml", "type = \"excitation_trace\"\nend_time = 0.01\n");
  const Result r = run("run s.toml --out out --set excitation.amplitud=1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, std::string("error: --set excitation.amplitud=1: unknown key 'excitation.amplitud' in excitation "
                               "'sinusoidal'; did you mean 'amplitude'?\n"
                               "  valid keys: amplitude, frequency, ramp_time, gravity\n") +
                       kSinusoidalNote);
}

TEST_F(Cli, UnknownKindAndPluginInDescribe) {
  Result r = run("describe excitaton/sinusoidal");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: unknown plugin kind 'excitaton'; did you mean 'excitation'?\n"
                   "  kinds: contact_law, excitation, initial_profile, initial_terrain, transport_law, analysis, fitting_model, measurement, study\n");
  r = run("describe excitation/seismic");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "error: unknown excitation 'seismic'");
}

TEST_F(Cli, UsageErrorExitsWithTwo) {
  EXPECT_EQ(run("frobnicate").code, 2);
  EXPECT_EQ(run("run").code, 2);
}

TEST_F(Cli, DescribeListsEveryParameterWithUnitDefaultAndConstraint) {
  const Result r = run("describe excitation/seismic_decay");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* row : {"impactor_diameter        real      m             4.0            impactor_diameter > 0",
                          "quality_factor           real      1             2000.0         quality_factor > 0",
                          "frequency                real      Hz            20.0           frequency > 0",
                          "peak_velocity            real      m/s           unset          peak_velocity > 0",
                          "seismic_efficiency       real      1             0.0001         0 < seismic_efficiency <= 1"})
    EXPECT_NE(r.out.find(row), std::string::npos) << "missing row: " << row << "\n" << r.out;
}

TEST_F(Cli, ListShowsEveryKind) {
  const Result r = run("list");
  ASSERT_EQ(r.code, 0);
  for (const char* k : {"contact_law\n", "excitation\n", "transport_law\n", "fitting_model\n", "measurement\n", "study\n"})
    EXPECT_NE(r.out.find(k), std::string::npos) << k;
  EXPECT_NE(r.out.find("  sinusoidal "), std::string::npos);
  // Issue 15: the DEM's measurements are plugins like every other kind.
  const Result m = run("list measurement");
  ASSERT_EQ(m.code, 0) << m.err;
  for (const char* name : {"surface_profile", "depth_profiles", "base_force", "vibration_power", "potential_energy", "kinetic_energy",
                           "outflow", "snapshots"})
    EXPECT_NE(m.out.find(std::string("  ") + name + " "), std::string::npos) << name << "\n" << m.out;
}

TEST_F(Cli, RunWritesReadableHdf5WithProvenanceAndAFigure) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/excitation_trace/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --set excitation.frequency=100");
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(dir_ / "out/run.h5"));
  EXPECT_TRUE(fs::exists(dir_ / "out/figures/excitation.png"));
  EXPECT_NE(r.out.find("wrote out/run.h5"), std::string::npos) << r.out;
  EXPECT_EQ(std::system(("h5dump -H '" + (dir_ / "out/run.h5").string() + "' >/dev/null").c_str()), 0);
  // h5py sees /parameters with the resolved config, the override, and units on every dataset.
  write("check.py",
        "import h5py, json, sys\n"
        "f = h5py.File('out/run.h5', 'r')\n"
        "p = f['parameters'].attrs\n"
        "cfg = json.loads(p['config'])\n"
        "assert cfg['excitation']['frequency'] == 100.0, cfg\n"
        "assert json.loads(p['overrides']) == ['excitation.frequency=100'], p['overrides']\n"
        "assert p['seed'] == 1 and p['vibroheap_version'] and p['git_sha']\n"
        "missing = []\n"
        "f.visititems(lambda n, o: missing.append(n) if isinstance(o, h5py.Dataset) and 'unit' not in o.attrs else None)\n"
        "assert not missing, missing\n"
        "assert f['observables/gamma/value'].attrs['unit'] == '1'\n"
        "assert f['observables/base_position/value'].attrs['unit'] == 'm'\n"
        "print('ok')\n");
  const Result py = {std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " check.py >py.txt 2>&1").c_str()),
                     slurp(dir_ / "py.txt"), ""};
  EXPECT_EQ(py.code, 0) << py.out;
}

TEST_F(Cli, ContinuumStudyReducedRunWritesProfilesForEachLaw) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/continuum_relaxation/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --set 'output_times=[0.0, 0.1, 0.2]' --set cell_size=1.0 "
                       "--set frame_interval=0.05");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "out/figures/profiles.png"));
  write("check.py",
        "import h5py, numpy as np\n"
        "f = h5py.File('out/run.h5', 'r')\n"
        "for g in ('profiles/h', 'profiles/h_ndt', 'profiles/h_ndt_shear_band'):\n"
        "    assert f[g + '/value'].shape == (5, 40), f[g + '/value'].shape  # frames at 0, 0.05, ..., 0.2 s\n"
        "    assert f[g].attrs['geometry'] == 'axisymmetric'\n"
        "    assert f[g + '/r'].attrs['unit'] == 'm' and f[g + '/time'].attrs['unit'] == 's'\n"
        "assert f['profiles/h'].attrs['transport_law'] == 'ndt'\n"
        "h = f['profiles/h/value'][()]\n"
        "assert abs(h[0, 0] - 0.01) < 1e-4 and h[4, 0] < h[0, 0]\n"
        "assert f['analysis/h_ndt/flux'].shape[0] == 4  # the shipped [analysis]: four positions\n"
        "assert 'efficiency' in list(f['fits/h_ndt/ndt/names'].asstr()[()])  # and its [[fits]]\n"
        "v = f['observables/volume_ndt/value'][()] - f['observables/boundary_volume_ndt/value'][()]\n"
        "assert np.ptp(v) < 1e-13 * v[0], v\n"
        "print('ok')\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " check.py >py.txt 2>&1").c_str()), 0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, FiguresDrawnSideBySideAreTheFiguresDrawnOneByOne) {
  // plot_figures.py draws a run's figures by several processes; each must come out as one process
  // draws it, and data a figure names but the file lacks must still fail the plot (exit 5 inside).
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/continuum_relaxation/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --no-plot --set 'output_times=[0.0, 0.1, 0.2]' "
                       "--set cell_size=1.0 --set frame_interval=0.05");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = std::string(VIBROHEAP_SOURCE_DIR) + "/scripts/plot_figures.py";
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " '" + script +
                         "' out/run.h5 two --jobs 2 && " VIBROHEAP_TEST_PYTHON " '" + script + "' out/run.h5 one --jobs 1")
                            .c_str()),
            0);
  std::size_t figures = 0;
  for (const auto& e : fs::directory_iterator(dir_ / "one")) {
    if (e.path().extension() != ".png") continue;
    ++figures;
    EXPECT_EQ(slurp(e.path()), slurp(dir_ / "two" / e.path().filename())) << e.path().filename();
  }
  EXPECT_GE(figures, 3u);
  write("damage.py",
        "import h5py, json\n"
        "f = h5py.File('out/run.h5', 'a')\n"
        "spec = json.loads(f['figures'].attrs['spec'])\n"
        "del f[spec[-1]['panels'][0]['series'][0]['y']]\n");
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " damage.py").c_str()), 0);
  const Result plot = run("plot out");
  EXPECT_NE(plot.code, 0);
  EXPECT_NE(plot.err.find("a figure names data the file does not hold"), std::string::npos) << plot.err;
}

TEST_F(Cli, ARunFileCanStartTheNextRun) {
  // profile_file reads /profiles/h of an earlier run: relaxing 0.2 s, then 0.2 s more, equals 0.4 s.
  write("a.toml", "type = \"continuum_relaxation\"\ncell_size = 1.0\noutput_times = [0.0, 0.2, 0.4]\nrtol = 1e-9\n");
  write("b.toml", "type = \"continuum_relaxation\"\ncell_size = 1.0\noutput_times = [0.0, 0.2]\nrtol = 1e-9\n"
                  "[initial]\ntype = \"profile_file\"\nfile = \"first/run.h5\"\ntime = 0.2\n");
  ASSERT_EQ(run("run a.toml --out first --quiet --no-plot").code, 0);
  const Result r = run("run b.toml --out second --quiet --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  write("check.py",
        "import h5py, numpy as np\n"
        "a = h5py.File('first/run.h5')['profiles/h/value'][()]\n"
        "b = h5py.File('second/run.h5')['profiles/h/value'][()]\n"
        "assert np.max(np.abs(b[0] - a[1])) < 1e-15, 'initial profile not read back exactly'\n"
        "assert np.max(np.abs(b[1] - a[2])) < 1e-8, np.max(np.abs(b[1] - a[2]))\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " check.py >py.txt 2>&1").c_str()), 0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, ExplicitSchemeRefusesAnUnstableConeWithAPhysicsError) {
  write("s.toml",
        "type = \"continuum_relaxation\"\nscheme = \"explicit\"\noutput_times = [0.0, 0.05]\n"
        "[initial]\ntype = \"cone\"\nslope = 0.45\n");
  const Result r = run("run s.toml --out out --quiet");
  EXPECT_EQ(r.code, 3) << r.err;
  const std::string prefix = "error: explicit scheme: time_step = 1e-05 s exceeds the stability bound 1/max|J_ii| = ";
  ASSERT_EQ(r.err.substr(0, prefix.size()), prefix);
  EXPECT_LT(std::stod(r.err.substr(prefix.size())), 1e-5);  // the bound it names is the one violated
  EXPECT_NE(r.err.find("use scheme = \"implicit\" or a time_step below the bound"), std::string::npos) << r.err;
  expect_no_output();
}

TEST_F(Cli, MalformedProfileCsvIsReportedWithItsLine) {
  write("heap.csv", "r,h\n0,10\n5,9.x\n");
  write("s.toml", "type = \"continuum_relaxation\"\n[initial]\ntype = \"profile_file\"\nfile = \"heap.csv\"\n");
  Result r = run("run s.toml --out out --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: heap.csv:3:1: expected two numbers 'r,h', got '5,9.x'\n");
  write("heap.csv", "r,h\n0,10\n5,9\n4,8\n");
  r = run("run s.toml --out out --quiet");
  EXPECT_EQ(r.err, "error: heap.csv:4:1: r must increase from row to row: 4 follows 5\n");
  expect_no_output();
}

TEST_F(Cli, InterruptedRunExitsWith130AndLeavesNoFile) {
  write("s.toml", "type = \"continuum_relaxation\"\nscheme = \"explicit\"\noutput_times = [0.0, 1000.0]\n");
  const std::string cmd = "cd '" + dir_.string() + "' && ('" VIBROHEAP_BINARY "' run s.toml --out out --quiet 2>err.txt & "
                          "pid=$!; sleep 1; kill -INT $pid; wait $pid; echo $? >code.txt)";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(slurp(dir_ / "code.txt"), "130\n") << slurp(dir_ / "err.txt");
  EXPECT_EQ(slurp(dir_ / "err.txt"), "error: interrupted by SIGINT during continuum_relaxation; partial output removed\n");
  expect_no_output();
}

TEST_F(Cli, AnalyzeReadsARunFileOrALabCsvAndWritesTheSameAnalysis) {
  write("s.toml", "type = \"continuum_relaxation\"\ncell_size = 1.0\nframe_interval = 0.02\noutput_times = [0.0, 1.0]\n");
  ASSERT_EQ(run("run s.toml --out relax --quiet --no-plot").code, 0);
  Result r = run("analyze relax/run.h5 --positions 10,20,30 --out from_h5 --quiet --set surface_velocity=false");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "from_h5/figures/velocity_slope_h.png"));
  // The same profiles as a lab CSV give the same numbers.
  write("export.py",
        "import h5py\n"
        "g = h5py.File('relax/run.h5')['profiles/h']\n"
        "with open('lab.csv', 'w') as f:\n"
        "    f.write('# geometry: axisymmetric\\n# units: time=s, r=m, h=m\\ntime,r,h\\n')\n"
        "    for k, t in enumerate(g['time'][()]):\n"
        "        for r, h in zip(g['r'][()], g['value'][k]):\n"
        "            f.write('%.17g,%.17g,%.17g\\n' % (t, r, h))\n"
        "print('ok')\n");
  ASSERT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " export.py >py.txt 2>&1").c_str()), 0)
      << slurp(dir_ / "py.txt");
  r = run("analyze lab.csv --positions 10,20,30 --out from_csv --quiet --no-plot --set surface_velocity=false");
  ASSERT_EQ(r.code, 0) << r.err;
  write("compare.py",
        "import h5py, numpy as np\n"
        "a = h5py.File('from_h5/run.h5')['analysis/h']\n"
        "b = h5py.File('from_csv/run.h5')['analysis/h']\n"
        "assert a['flux'].shape == (3, len(a['bin_start'])), a['flux'].shape\n"
        "assert np.array_equal(a['flux'][()], b['flux'][()]) and np.array_equal(a['slope'][()], b['slope'][()])\n"
        "assert a['flux'].attrs['unit'] == 'm^2/s'\n"
        "v = a['mean_velocity'][()]\n"
        "assert np.all(v[np.isfinite(v)] > 0)\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && " VIBROHEAP_TEST_PYTHON " compare.py >py.txt 2>&1").c_str()), 0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, AnalyzeReportsBadOptionsAndMissingProfiles) {
  Result r = run("analyze nothing.csv --out x");
  EXPECT_EQ(r.code, 5);
  EXPECT_EQ(r.err, "error: nothing.csv: cannot open profile file\n");
  r = run("analyze nothing.csv --set slope_windw=3");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')),
            "error: --set slope_windw=3: unknown key 'slope_windw' in analysis 'profile_analysis'; did you mean 'slope_window'?");
}

TEST_F(Cli, FitReadsACsvOfNamedColumnsAndPrintsItsTable) {
  std::string csv = "# units: slope=1, mean_velocity=mm/s\nslope,mean_velocity\n";
  for (int i = 1; i <= 20; ++i) {
    const double S = 0.02 * i, v = 0.068 * 50.26548245743669 / (0.45 * 0.45) * S / (1 - S * S / (0.45 * 0.45));
    char row[64];
    std::snprintf(row, sizeof row, "%.17g,%.17g\n", S, v);
    csv += row;
  }
  write("data.csv", csv);
  Result r = run("fit ndt data.csv --out fitted --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("ndt: 20 points, CONVERGENCE"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  efficiency                      0.068"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  friction                         0.45        (fixed)  1"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "fitted/run.h5"));
  r = run("fit ndt data.csv --set y=velocity --out x --no-plot");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "error: ndt: the data has no column 'velocity'\n  columns: mean_velocity, slope\n");
  r = run("fit ndt data.csv --set friction=0.3 --out x --no-plot");
  EXPECT_EQ(r.code, 3) << r.err;
  r = run("fit ndtt data.csv");
  EXPECT_EQ(r.err.substr(0, r.err.find('\n')), "error: vibroheap fit:1:8: unknown fitting_model 'ndtt'; did you mean 'ndt'?");
}

// Issue 8: each continuum-side study in a reduced mode, checking its key numbers.
int python_check(const fs::path& dir, const std::string& script) {
  std::ofstream(dir / "check.py") << script;
  return std::system(("cd '" + dir.string() + "' && " VIBROHEAP_TEST_PYTHON " check.py >py.txt 2>&1").c_str());
}

TEST_F(Cli, RoeringVsNdtStudyMatchesTheSteadyProfileAndFitsBothLaws) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/roering_vs_ndt/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --no-plot --set cell_size=6 --set 'fluxes=[100.0, 400.0, 700.0, 1000.0]'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("roering1999"), std::string::npos);
  EXPECT_EQ(python_check(dir_,
                         "import h5py\n"
                         "f = h5py.File('out/run.h5')\n"
                         "s = f['analysis/steady'].attrs\n"
                         "assert s['max_difference_solver_analytic'] <= 1.5 * s['solver_error_estimate_max'], dict(s)\n"
                         "n = f['fits/global_slope/ndt_steady_flow/value'][()]\n"
                         "assert abs(n[0] / 0.068 - 1) < 1e-3 and abs(n[1] / 0.45 - 1) < 1e-3, n\n"
                         "k = f['fits/global_slope/roering1999/value'][()]\n"
                         "assert 800 < k[0] < 1300 and 0.36 < k[1] < 0.42, k  # thesis: 1.0e3 mm2/s, 0.38\n"),
            0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, RandomWalkStudyReproducesTheRiseTimes) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/random_walk/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --no-plot --set cycles=12 --set steps_per_cycle=200 --set transient_cycles=4");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(python_check(dir_,
                         "import h5py, numpy as np\n"
                         "g = h5py.File('out/run.h5')['analysis/rise_time']\n"
                         "a, b = g['integrated'][()], g['closed_form'][()]\n"
                         "assert np.allclose(a, b, rtol=1e-4), (a, b)\n"
                         "assert np.allclose(b, [0.72, 1.4, 4.0, 35.0], rtol=0.06), b  # the thesis's times\n"),
            0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, ItokawaCraterStudyReproducesTheImpactModelAndErasesSmallCraters) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/itokawa_crater/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --no-plot --set 'impactor_diameters=[4.0]' --set cells=40");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(python_check(dir_,
                         "import h5py\n"
                         "f = h5py.File('out/run.h5')\n"
                         "s = f['analysis/seismic'].attrs\n"
                         "assert abs(s['vibration_velocity_at_0'] / 5.7e-2 - 1) < 0.01, s['vibration_velocity_at_0']  # (6.22)\n"
                         "assert abs(s['seismic_duration'] - 15.9) < 0.05\n"
                         "assert 1e-3 <= s['erased_diameter_6_24_typical_velocity'] < 1e-2  # (6.24): ~1e-3 m\n"
                         "d = f['analysis/erasure/largest_erased_diameter'][0]\n"
                         "assert 0.05 < d < 0.5, d  # the continuum run (README: 0.13 m)\n"
                         "depth = f['observables/crater_depth/value'][()]\n"
                         "assert depth[-1] < 0.3 * depth[0], depth  # the 0.1 m crater is mostly filled\n"),
            0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, FitLabDataRecoversCAndC0FromTheShippedSample) {
  const std::string study = std::string(VIBROHEAP_SOURCE_DIR) + "/studies/fit_lab_data/study.toml";
  const Result r = run("run '" + study + "' --out out --quiet --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(python_check(dir_,
                         "import h5py\n"
                         "f = h5py.File('out/run.h5')\n"
                         "c, sc = f['fits/h/ndt/value'][0], f['fits/h/ndt/stddev'][0]\n"
                         "c0, sc0 = f['fits/h/ndt_surface/value'][0], f['fits/h/ndt_surface/stddev'][0]\n"
                         "assert abs(c / 0.068 - 1) < 0.02, c  # the sample's NDT relaxation: c = 0.068\n"
                         "assert abs(c0 - 0.11) < 3 * sc0 and abs(c0 / 0.11 - 1) < 0.15, (c0, sc0)  # surface grains: 0.11\n"),
            0)
      << slurp(dir_ / "py.txt");
}

TEST_F(Cli, SyntheticProfilerWritesACsvThatFitLabDataReads) {
  write("p.toml", "type = \"synthetic_profiler\"\nduration = 0.5\ncell_size = 0.2\ncsv = \"lab.csv\"\n");
  ASSERT_EQ(run("run p.toml --out gen --quiet --no-plot").code, 0);
  ASSERT_TRUE(fs::exists(dir_ / "gen" / "lab.csv"));
  write("f.toml", "type = \"fit_lab_data\"\nfile = \"gen/lab.csv\"\n");
  const Result r = run("run f.toml --out fit --quiet --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("imported gen/lab.csv: 26 profiles × 200 samples"), std::string::npos) << r.out;
}

TEST_F(Cli, ValidateAcceptsEveryShippedStudy) {
  for (const auto& e : fs::directory_iterator(fs::path(VIBROHEAP_SOURCE_DIR) / "studies")) {
    if (!fs::exists(e.path() / "study.toml")) continue;
    const Result r = run("validate '" + (e.path() / "study.toml").string() + "'");
    EXPECT_EQ(r.code, 0) << e.path() << ": " << r.err;
  }
}

TEST_F(Cli, PluginDocsAreGeneratedFromTheRegistry) {
  // Issue 17: docs/plugins.md is what `describe --json` says, so it cannot drift from the code.
  const Result json = run("describe --json");
  ASSERT_EQ(json.code, 0) << json.err;
  EXPECT_NE(json.out.find("\"si_factor\": 0.001"), std::string::npos);
  write("plugins.json", json.out);
  const std::string cmd = "cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' '" VIBROHEAP_SOURCE_DIR
                          "/scripts/plugin_docs.py' < plugins.json > plugins.md";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(slurp(dir_ / "plugins.md") == slurp(fs::path(VIBROHEAP_SOURCE_DIR) / "docs/plugins.md"))
      << "docs/plugins.md is stale; regenerate it:\n  build/vibroheap describe --json | /usr/bin/python3 scripts/plugin_docs.py > docs/plugins.md";
  const Result one = run("describe --json fitting_model/ndt");
  EXPECT_EQ(one.code, 0);
  EXPECT_NE(one.out.find("\"follows\": {\n        \"quantity\": \"vibration_velocity\""), std::string::npos) << one.out;
}

TEST_F(Cli, WritingPluginsShowsTheShippedExamples) {
  // Issue 17: the tutorial's code is the shipped, compiled and tested plugin, byte for byte.
  const std::string doc = slurp(fs::path(VIBROHEAP_SOURCE_DIR) / "docs/writing-plugins.md");
  const std::string marker = "<!-- verbatim: ";
  int blocks = 0;
  for (std::size_t at = doc.find(marker); at != std::string::npos; at = doc.find(marker, at + 1)) {
    const std::size_t end = doc.find(" -->", at);
    const std::string path = doc.substr(at + marker.size(), end - at - marker.size());
    const std::size_t code = doc.find("```cpp\n", end) + 7, close = doc.find("```\n", code);
    EXPECT_TRUE(doc.substr(code, close - code) == slurp(fs::path(VIBROHEAP_SOURCE_DIR) / path))
        << "docs/writing-plugins.md shows an old " << path << "; paste the file again";
    ++blocks;
  }
  EXPECT_EQ(blocks, 2);
}

}  // namespace

namespace {
// Requirement (issue 37, item 4): fits of several models to the same data are set side by side by
// AIC and BIC, in the output and in the run file.
TEST_F(Cli, FitsOfTheSameDataAreComparedByTheirInformationCriteria) {
  const Result r = run("run '" VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml' --set cell_size=2.0 "
                       "--set 'output_times=[0.0, 0.5, 1.0]' --out cmp --no-plot "
                       "--set 'fits=[{type = \"ndt\"}, {type = \"ndt\", fix_friction = true, friction = 0.5}]'");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("model comparison on h_ndt (the same"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ndt_1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("95 % = ±"), std::string::npos) << r.out;
  write("check.py", "import h5py\nf = h5py.File('cmp/run.h5')\n"
                    "assert f['fits/h_ndt'].attrs['preferred_by_aic'] == 'ndt', f['fits/h_ndt'].attrs['preferred_by_aic']\n"
                    "a, b = (f['fits/h_ndt/' + m].attrs['aic'] for m in ('ndt', 'ndt_1'))\nassert a < b, (a, b)\n"
                    "assert f['fits/h_ndt/ndt/interval95'].shape == (2,)\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' check.py").c_str()), 0);
  // Two laws fitted to the same flux by the generic law fit: keyed by law, compared side by side,
  // NDT's own profiles preferring NDT; a critical slope the data leave open is refused (exit 4).
  const std::string base = "run '" VIBROHEAP_SOURCE_DIR "/studies/continuum_relaxation/study.toml' --set cell_size=2.0 "
                           "--set 'output_times=[0.0, 0.5, 1.0]' --no-plot ";
  const Result laws = run(base + "--out laws --set 'fits=[{type = \"law\", free = \"efficiency, friction\", data = \"flux\", "
                                 "law = {type = \"ndt\"}}, {type = \"law\", free = \"diffusivity\", data = \"flux\", "
                                 "law = {type = \"roering1999\", critical_slope = 0.45}}]'");
  ASSERT_EQ(laws.code, 0) << laws.err;
  EXPECT_NE(laws.out.find("model comparison on h_ndt (the same"), std::string::npos) << laws.out;
  write("laws.py", "import h5py\nf = h5py.File('laws/run.h5')\nassert f['fits/h_ndt'].attrs['preferred_by_aic'] == 'law_ndt'\n"
                   "assert 'law_roering1999' in f['fits/h_ndt']\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' laws.py").c_str()), 0);
  const Result open = run(base + "--out open --set 'fits=[{type = \"law\", free = \"diffusivity, critical_slope\", data = \"flux\", "
                                 "law = {type = \"roering1999\", critical_slope = 0.6}}]'");
  EXPECT_EQ(open.code, 4) << open.err;
  EXPECT_NE(open.err.find("the data do not determine critical_slope"), std::string::npos) << open.err;
}
}  // namespace

namespace {
// Requirement (issue 37, item 3): a [[fits]] entry names the analyses it fits, by label or by law:
// NDT and Roering in one run, each fitted to its own law's profiles (the generic law fit
// recovers Roering's K = 80 mm²/s, S_c = 0.45 from its own profiles at their (S, h)); a name that is
// no analysis of the run is refused with the run's analyses.
TEST_F(Cli, FitsAimedAtTheirAnalysesFitEachLawToItsOwnProfiles) {
  write("aim.toml", "type = \"continuum_relaxation\"\ncell_size = 1.0\noutput_times = [0.0, 0.5, 1.0, 2.0]\nframe_interval = 0.02\n[excitation]\ntype = \"sinusoidal\"\nramp_time = 0.0\n[[laws]]\ntype = \"ndt\"\n[[laws]]\ntype = \"roering1999\"\ndiffusivity = 80.0\ncritical_slope = 0.45\n[analysis]\ntype = \"profile_analysis\"\npositions = [5.0, 15.0, 25.0, 35.0]\nslope_window = 4.0\nsurface_velocity = false\nshear_band = false\n[[fits]]\ntype = \"law\"\nanalyses = \"ndt\"\nfree = \"efficiency, friction\"\ndata = \"flux\"\nlaw = {type = \"ndt\"}\n[[fits]]\ntype = \"law\"\nanalyses = \"h_roering1999\"\nfree = \"diffusivity, critical_slope\"\nlaw = {type = \"roering1999\"}\n");
  const Result r = run("run aim.toml --out aim --no-plot");
  ASSERT_EQ(r.code, 0) << r.err;
  write("aim.py", "import h5py\nf = h5py.File('aim/run.h5')\n"
                  "assert list(f['fits/h_ndt']) == ['law_ndt'] and list(f['fits/h_roering1999']) == ['law_roering1999']\n"
                  "k, sc = f['fits/h_roering1999/law_roering1999/value'][:]\nassert abs(k / 80 - 1) < 0.02 and abs(sc / 0.45 - 1) < 0.02, (k, sc)\n");
  EXPECT_EQ(std::system(("cd '" + dir_.string() + "' && '" VIBROHEAP_TEST_PYTHON "' aim.py").c_str()), 0);
  const Result wrong = run("run aim.toml --out wrong --no-plot --set 'fits.1.analyses=\"h_roering\"'");
  EXPECT_EQ(wrong.code, 2) << wrong.err;
  EXPECT_NE(wrong.err.find("'h_roering' is no analysis of this run (its analyses: h_ndt, ndt, h_roering1999, roering1999)"),
            std::string::npos) << wrong.err;
}
}  // namespace
