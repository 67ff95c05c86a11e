// Scene parsing: defaults, round trip, overrides, and every kind of bad input.
#include <gtest/gtest.h>

#include <string>
#include <toml++/toml.h>

#include "core/error.h"
#include "io/scene_io.h"

namespace drumsim {
namespace {

std::string error_of(const std::string& text, const std::vector<std::string>& sets = {}) {
  try {
    parse_scene(text, "bad.toml", sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, EmptyFileGivesThePaperDefaults) {
  const Scene s = parse_scene("", "x.toml");
  EXPECT_EQ(s.name, "x");
  EXPECT_DOUBLE_EQ(s.drum.diameter, 0.060);
  EXPECT_DOUBLE_EQ(s.drum.rpm, 50.0);
  EXPECT_DOUBLE_EQ(s.tablet_material.youngs_modulus, 1e5);
  EXPECT_DOUBLE_EQ(s.tablets.fill, 0.30);
  EXPECT_DOUBLE_EQ(s.simulation.dt, 0.0);  // auto
  EXPECT_DOUBLE_EQ(s.spray.diameter, 0.016);
}

TEST(Scene, ResolvedSceneRoundTripsExactly) {
  const Scene a = parse_scene(R"(
[simulation]
dt = 1.25e-4
seed = 42
[drum]
rpm = 75.5
end_walls = "stationary"
[tablets]
count = 300
diameter = 0.003
[[planes]]
point = [0.0, -0.01, 0.0]
normal = [0.0, 2.0, 0.0]
[spray]
center = [0.001, 0.002, 0.0]
direction = "vertical"
[analysis]
alpha_trace_ids = [4, 5]
)", "a.toml");
  const std::string text = scene_to_toml(a);
  const Scene b = parse_scene(text, "a.toml");
  EXPECT_EQ(text, scene_to_toml(b));
  EXPECT_DOUBLE_EQ(b.simulation.dt, 1.25e-4);
  EXPECT_EQ(b.simulation.seed, 42u);
  EXPECT_EQ(b.drum.end_walls, EndWalls::kStationary);
  EXPECT_EQ(b.tablets.count, 300);
  ASSERT_EQ(b.planes.size(), 1u);
  EXPECT_DOUBLE_EQ(b.planes[0].normal.y, 1.0);  // normalised
  EXPECT_EQ(b.spray.center_mode, SprayCenter::kPoint);
  EXPECT_DOUBLE_EQ(b.spray.center.y, 0.002);
  EXPECT_EQ(b.spray.direction_mode, SprayDirection::kVertical);
  EXPECT_EQ(b.analysis.alpha_trace_ids, (std::vector<int>{4, 5}));
}

// toml_quote(s) reads back as s: quotes, backslashes, newlines, tabs and other control
// characters escaped (a raw newline or control character is not allowed in a TOML string).
TEST(Scene, TomlQuoteReadsBackAsTheSameString) {
  const std::string odd[] = {"plain", "with \"quotes\" and \\ backslash", "two\nlines\tand tab",
                             std::string("nul\0and\x01\x1f\x7f", 11), "caf\xc3\xa9"};
  for (const std::string& s : odd) {
    const toml::table t = toml::parse("x = " + toml_quote(s));
    EXPECT_EQ(t["x"].value<std::string>(), s) << toml_quote(s);
  }
}

TEST(Scene, SetOverridesKeysOfAnyType) {
  const Scene s = parse_scene("[drum]\nrpm = 50.0\n", "o.toml",
                              {"drum.rpm=100", "drum.end_walls=stationary", "simulation.dt=auto",
                               "world.gravity=[0, -1, 0]", "spray.direction=[0,-1,0]"});
  EXPECT_DOUBLE_EQ(s.drum.rpm, 100.0);
  EXPECT_EQ(s.drum.end_walls, EndWalls::kStationary);
  EXPECT_DOUBLE_EQ(s.world.gravity.y, -1.0);
  EXPECT_EQ(s.spray.direction_mode, SprayDirection::kVector);
}

TEST(Scene, UnknownKeyNamesFileLineKeyAndSuggestion) {
  const std::string e = error_of("[drum]\ndiameter = 0.06\ndiamter = 0.06\n");
  EXPECT_NE(e.find("bad.toml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'drum.diamter'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'drum.diameter'"), std::string::npos) << e;
}

// A quoted key with a dot is one key of that name: unknown, also beside the real key (it was
// taken for the used drum.rpm and ignored).
TEST(Scene, AQuotedKeyWithADotIsUnknown) {
  for (const char* text : {"\"drum.rpm\" = 5.0\n", "\"drum.rpm\" = 5.0\n[drum]\nrpm = 50.0\n"})
    EXPECT_NE(error_of(text).find("bad.toml:1: key 'drum.rpm': unknown key: a quoted key with a "
                                  "dot"),
              std::string::npos)
        << error_of(text);
}

TEST(Scene, UnknownTableIsAnError) {
  const std::string e = error_of("[drumm]\nrpm = 3.0\n");
  EXPECT_NE(e.find("bad.toml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}

// A plane without a normal names its [[planes]] line (it named none: the key is absent), and a
// zero normal its own line; the reference no longer suggests [0, 0, 0] as a default.
TEST(Scene, APlaneNeedsANonZeroNormalAndSaysWhere) {
  EXPECT_NE(error_of("[drum]\nenabled = true\n[[planes]]\npoint = [0.0, 0.0, 0.0]\n")
                .find("bad.toml:3: key 'planes[0].normal': missing: every plane needs its normal"),
            std::string::npos)
      << error_of("[drum]\nenabled = true\n[[planes]]\npoint = [0.0, 0.0, 0.0]\n");
  EXPECT_NE(error_of("[[planes]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 0.0]\n")
                .find("bad.toml:3: key 'planes[0].normal': must be non-zero"),
            std::string::npos);
  EXPECT_NE(scene_schema_markdown().find("required, non-zero"), std::string::npos);
}

TEST(Scene, OutOfRangeValuesAreErrors) {
  EXPECT_NE(error_of("[tablets]\ndiameter = -0.004\n").find("bad.toml:2: key 'tablets.diameter'"),
            std::string::npos);
  EXPECT_NE(error_of("[material.tablet]\nrestitution = 1.5\n").find("material.tablet.restitution"),
            std::string::npos);
  EXPECT_NE(error_of("[material.wall]\nrestitution = 0.0\n").find("out of range (0, 1]"),
            std::string::npos);
  EXPECT_NE(error_of("[tablets]\nfill = 0.7\n").find("tablets.fill"), std::string::npos);
  EXPECT_NE(error_of("[material.tablet]\npoisson_ratio = 0.5\n").find("poisson_ratio"),
            std::string::npos);
  EXPECT_NE(error_of("[simulation]\ndt = -1e-4\n").find("simulation.dt"), std::string::npos);
  EXPECT_NE(error_of("[simulation]\nseed = -3\n").find("must be >= 0"), std::string::npos);
  EXPECT_NE(error_of("[simulation]\nduration = 0.3\n[analysis]\ncov_fit_start = 100.0\n")
                .find("key 'analysis.cov_fit_start': 100 s leaves the CoV fit no time"),
            std::string::npos)
      << error_of("[simulation]\nduration = 0.3\n[analysis]\ncov_fit_start = 100.0\n");
  // Trace ids past 32 bits wrapped (4294967296 -> 0) without a word.
  EXPECT_NE(error_of("[analysis]\nalpha_trace_ids = [1, 4294967296]\n")
                .find("bad.toml:2: key 'analysis.alpha_trace_ids': 4294967296 is not a tablet id"),
            std::string::npos)
      << error_of("[analysis]\nalpha_trace_ids = [1, 4294967296]\n");
}

TEST(Scene, WrongTypesAreErrors) {
  EXPECT_NE(error_of("[drum]\nrpm = \"fast\"\n").find("expected a number, got a string"),
            std::string::npos);
  EXPECT_NE(error_of("[drum]\nenabled = 1\n").find("expected true or false"), std::string::npos);
  EXPECT_NE(error_of("[tablets]\ncount = 10.5\n").find("expected an integer"), std::string::npos);
  EXPECT_NE(error_of("[world]\ngravity = [0, -9.81]\n").find("3 numbers"), std::string::npos);
  EXPECT_NE(error_of("[drum]\nend_walls = \"open\"\n").find("is not one of"), std::string::npos);
  EXPECT_NE(error_of("[simulation]\ndt = \"fast\"\n").find("\"auto\""), std::string::npos);
  EXPECT_NE(error_of("drum = 3\n").find("must be a table"), std::string::npos);
}

TEST(Scene, SyntaxErrorNamesLineAndColumn) {
  const std::string e = error_of("[drum]\nrpm = = 3\n");
  EXPECT_NE(e.find("bad.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("syntax error"), std::string::npos) << e;
}

TEST(Scene, CrossKeyRulesAreChecked) {
  EXPECT_NE(error_of("[tablets]\ncount = 10\nfill = 0.2\n").find("exclusive"), std::string::npos);
  EXPECT_NE(error_of("[drum]\nenabled = false\n").find("without a drum"), std::string::npos);
  EXPECT_NE(error_of("[[planes]]\npoint = [0,0,0]\nnormal = [0,0,0]\n").find("planes[0].normal"),
            std::string::npos);
  // Nothing left to analyse: the analysis starting after the run, or sampling less than once.
  EXPECT_NE(error_of("[simulation]\nduration = 1.0\n[analysis]\nstart = 1.0\n")
                .find("key 'analysis.start': 1 s leaves no time to analyse"),
            std::string::npos);
  EXPECT_NE(error_of("[simulation]\nduration = 1.0\n[analysis]\nstart = 0.5\n"
                     "[output]\nsample_interval = 0.6\n")
                .find("key 'output.sample_interval': 0.6 s is longer than the analysed time"),
            std::string::npos);
}

// Without a drum a fill cannot size the bed: the error names the fill's line when one was given
// (it named tablets.count, a key not in the file, and no line), else drum.enabled's.
TEST(Scene, AFillWithoutADrumNamesItsLine) {
  EXPECT_NE(error_of("[drum]\nenabled = false\n[tablets]\nfill = 0.3\n")
                .find("bad.toml:4: key 'tablets.fill': a fill is a fraction of the drum's volume"),
            std::string::npos);
  EXPECT_NE(error_of("[drum]\nenabled = false\n")
                .find("bad.toml:2: key 'drum.enabled': without a drum the number of tablets"),
            std::string::npos);
  EXPECT_EQ(error_of("[drum]\nenabled = false\n[tablets]\ncount = 10\n"), "(no error)");
}

// Errors found after parsing (the fill, the time step, the backends) name the file and the line
// of the first of their keys written there; the command line when --set gave one of them; the
// file alone when all are at their defaults.
TEST(Scene, LaterErrorsNameTheLineOfTheirKey) {
  const std::string text = "[drum]\nrpm = 30.0\nend_walls = \"none\"\n\n[tablets]\nfill = 0.2\n";
  const Scene s = parse_scene(text, "cfg.toml");
  EXPECT_EQ(s.key_lines.at("drum.rpm"), 2);
  EXPECT_EQ(s.key_lines.at("drum.end_walls"), 3);
  EXPECT_EQ(s.key_lines.at("tablets.fill"), 6);
  EXPECT_EQ(s.key_lines.count("drum.diameter"), 0u);  // not written: its default
  Scene from_file = s;
  from_file.source_path = "cfg.toml";
  EXPECT_EQ(where_given(from_file, {"drum.end_walls"}), "cfg.toml:3: ");
  EXPECT_EQ(where_given(from_file, {"tablets.count", "tablets.fill"}), "cfg.toml:6: ");
  EXPECT_EQ(where_given(from_file, {"drum.diameter", "drum.length"}), "cfg.toml: ");
  // A key given by --set has no line in the file, and is blamed on the command line first.
  Scene set = parse_scene(text, "cfg.toml", {"tablets.fill=0.25"});
  set.source_path = "cfg.toml";
  EXPECT_EQ(set.key_lines.count("tablets.fill"), 0u);
  EXPECT_EQ(where_given(set, {"drum.end_walls", "tablets.fill"}),
            "command line (--set tablets.fill): ");
  EXPECT_EQ(where_given(Scene{}, {"drum.rpm"}), "");  // built in code
  // Keys in arrays of tables have lines too.
  const Scene planes =
      parse_scene("[drum]\nrpm = 30.0\n[[planes]]\npoint = [0.0, -0.01, 0.0]\n"
                  "normal = [0.0, 1.0, 0.0]\n",
                  "p.toml");
  EXPECT_EQ(planes.key_lines.at("planes[0].normal"), 5);
  // A table given by --set gives every key in it: none has a line, and the command line is
  // blamed for them (a rule about the wall's modulus named line 31 of the file for
  // --set 'material.tablet={...}'; 2026-12-17 review).
  Scene table = parse_scene(text, "cfg.toml", {"drum={rpm=5.0}", "planes=[]"});
  table.source_path = "cfg.toml";
  EXPECT_EQ(table.key_lines.count("drum.rpm"), 0u);
  EXPECT_EQ(where_given(table, {"drum.rpm"}), "command line (--set drum): ");
  EXPECT_EQ(where_given(table, {"planes[0].normal"}), "command line (--set planes): ");
  EXPECT_EQ(where_given(table, {"tablets.fill"}), "cfg.toml:6: ");
}

// set_gives: the key itself, a table above it, or a key below it; never a mere prefix.
TEST(Scene, ASetKeyGivesItsTableAndWhatIsInIt) {
  EXPECT_TRUE(set_gives("drum.rpm", "drum.rpm"));
  EXPECT_TRUE(set_gives("drum", "drum.rpm"));
  EXPECT_TRUE(set_gives("planes", "planes[0].normal"));
  EXPECT_TRUE(set_gives("drum.rpm", "drum"));
  EXPECT_FALSE(set_gives("drum.r", "drum.rpm"));
  EXPECT_FALSE(set_gives("dru", "drum.rpm"));
  EXPECT_FALSE(set_gives("drum.rpm", "drum.rpm_max"));
  EXPECT_FALSE(set_gives("spray", "drum.rpm"));
  // Of several that give it, the closest is blamed, by the parser and later rules alike: the
  // key itself, else the nearest table above it, else a key below it.
  const std::vector<std::string> both = {"drum", "drum.rpm", "spray"};
  ASSERT_NE(set_giving(both, "drum.rpm"), nullptr);
  EXPECT_EQ(*set_giving(both, "drum.rpm"), "drum.rpm");
  EXPECT_EQ(*set_giving(both, "drum.diameter"), "drum");
  EXPECT_EQ(*set_giving(both, "drum"), "drum");
  EXPECT_EQ(*set_giving(std::vector<std::string>{"drum.rpm", "planes"}, "drum"), "drum.rpm");
  EXPECT_EQ(*set_giving(std::vector<std::string>{"planes", "planes[0]"}, "planes[0].normal"),
            "planes[0]");
  EXPECT_EQ(set_giving(both, "tablets.fill"), nullptr);
  Scene s = parse_scene("[drum]\nrpm = 30.0\n", "cfg.toml", {"drum={rpm=5.0}", "drum.rpm=6.0"});
  s.source_path = "cfg.toml";
  EXPECT_EQ(where_given(s, {"drum.rpm"}), "command line (--set drum.rpm): ");
  try {
    parse_scene("[drum]\nrpm = 30.0\n", "cfg.toml",
                {"drum={diameter=0.05}", "drum.diameter=-0.06"});
    ADD_FAILURE() << "a negative diameter was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("command line (--set drum.diameter)"), std::string::npos)
        << e.what();
  }
}

// A spray beam given as a point and a direction must come within its radius of the drum
// (distance from the line x = (0.2, y, 0) to the drum of radius 0.03: 0.17 m); one through the
// drum, or grazing it within its radius, is fine; a "surface-normal" direction is not checked.
TEST(Scene, SprayBeamThatMissesTheDrumIsAnError) {
  const std::string far = error_of("[spray]\ncenter = [0.2, 0.0, 0.0]\ndirection = [0, -1, 0]\n");
  EXPECT_NE(far.find("bad.toml:2: key 'spray.center'"), std::string::npos) << far;
  EXPECT_NE(far.find("passes 0.17 m from the drum"), std::string::npos) << far;
  // Down past an end wall: 0.05 - 0.03 = 0.02 m, wider than 0.008.
  EXPECT_NE(error_of("[spray]\ncenter = [0.0, 0.05, 0.05]\ndirection = [0, -1, 0]\n")
                .find("passes 0.02 m"),
            std::string::npos);
  // A beam level with gravity (along the axis) or against it sprays the bed from the side or
  // from below: refused, naming the direction (it gave plausible statistics).
  for (const char* dir : {"[0, 0, 1]", "[0, 1, 0]", "[1, 0.2, 0]"}) {
    const std::string e =
        error_of(std::string("[spray]\ncenter = [0.0, 0.0, 0.0]\ndirection = ") + dir + "\n");
    EXPECT_NE(e.find("bad.toml:3: key 'spray.direction': must point downwards"),
              std::string::npos)
        << dir << ": " << e;
  }
  // "vertical" (along gravity) from beside the drum.
  EXPECT_NE(error_of("[spray]\ncenter = [0.05, 0.1, 0.0]\ndirection = \"vertical\"\n")
                .find("spray.center"),
            std::string::npos);
  EXPECT_EQ(error_of("[spray]\ncenter = [0.0, 0.1, 0.0]\ndirection = [0, -1, 0]\n"),
            "(no error)");
  EXPECT_EQ(error_of("[spray]\ncenter = [0.035, 0.1, 0.0]\ndirection = \"vertical\"\n"),
            "(no error)");  // 5 mm from the mantle, inside the 8 mm beam radius
  EXPECT_EQ(error_of("[spray]\ncenter = [0.2, 0.0, 0.0]\n"), "(no error)");  // surface-normal
}

// Two of tablets.count / fill / initial on the command line contradict each other (the last
// one won silently); one of them still replaces the file's.
TEST(Scene, ExclusiveTabletKeysTwiceOnTheCommandLineAreAnError) {
  const std::string e = error_of("", {"tablets.count=10", "tablets.fill=0.3"});
  EXPECT_NE(e.find("--set tablets.fill: tablets.count is also set"), std::string::npos) << e;
  EXPECT_NE(error_of("", {"tablets.initial=a.csv", "tablets.count=3"}).find("exclude each other"),
            std::string::npos);
  EXPECT_EQ(error_of("[tablets]\nfill = 0.2\n", {"tablets.count=10"}), "(no error)");
  EXPECT_EQ(error_of("", {"tablets.count=10", "tablets.count=20"}), "(no error)");
}

// `--set planes=[]` clears the file's planes (it was refused as "must be an array of
// tables"); a too-small drum given with --set blames drum.diameter, not the file's
// tablets.diameter line.
TEST(Scene, PlanesCanBeClearedAndTheDrumSizeIsBlamedWhenSet) {
  const Scene s = parse_scene("[[planes]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n", "p.toml",
                              {"planes=[]"});
  EXPECT_TRUE(s.planes.empty());
  const std::string e = error_of("[tablets]\ndiameter = 0.004\n", {"drum.diameter=0.0041"});
  EXPECT_NE(e.find("command line (--set drum.diameter): key 'drum.diameter': tablets must be "
                   "smaller than half the drum diameter (tablets.diameter = 0.004 m, "
                   "drum.diameter = 0.0041 m)"),
            std::string::npos)
      << e;
  EXPECT_NE(error_of("[tablets]\ndiameter = 0.04\n").find("bad.toml:2: key 'tablets.diameter'"),
            std::string::npos);
}

TEST(Scene, BadOverrideNamesTheCommandLine) {
  const std::string e = error_of("", {"drum.rpm=fast"});
  EXPECT_NE(e.find("command line (--set drum.rpm)"), std::string::npos) << e;
  EXPECT_NE(error_of("", {"drum.nope=1"}).find("unknown key"), std::string::npos);
  EXPECT_NE(error_of("", {"norpm"}).find("key.path=value"), std::string::npos);
  // A table the override made, or a key under an overridden array, is the command line's too.
  EXPECT_NE(error_of("", {"drumm.rpm=5"}).find("command line (--set drumm.rpm): key 'drumm'"),
            std::string::npos);
  EXPECT_NE(error_of("", {"planes=[{point=[0,0,0],normal=[0,0,0]}]"})
                .find("command line (--set planes): key 'planes[0].normal'"),
            std::string::npos);
  // Not silently read as something else: a trailing dot, a value over several lines.
  EXPECT_NE(error_of("", {"drum.rpm.=5"}).find("bad key path 'drum.rpm.'"), std::string::npos);
  EXPECT_NE(error_of("", {"drum.rpm=5\ndrum.rpm=7"}).find("spans lines"), std::string::npos);
}

// The scene's name names the default output directory, runs/<name>: never "." or "..".
TEST(Scene, TheNameIsTheFileStemAndNeverADotDirectory) {
  EXPECT_EQ(parse_scene("", "scenes/my_drum.toml").name, "my_drum");
  EXPECT_EQ(parse_scene("", "x/...toml").name, "scene");
  EXPECT_EQ(parse_scene("", "x/..toml").name, "scene");
}

TEST(Scene, MissingFileIsAnInputError) {
  EXPECT_THROW(load_scene("/nonexistent/scene.toml"), InputError);
}

TEST(Scene, SchemaDocumentsEveryTable) {
  const std::string md = scene_schema_markdown();
  for (const char* t : {"[simulation]", "[drum]", "[material.tablet]", "[material.wall]",
                        "[tablets]", "[[planes]]", "[spray]", "[output]", "[backend.bullet]"})
    EXPECT_NE(md.find(t), std::string::npos) << t;
}

}  // namespace
}  // namespace drumsim
