// The `romface` command line helps and refuses the impossible: an unknown command (also under
// `mapping`) or option is named with the closest known one by the runtime's rule
// (romface_suggest_name); a number that does not fit its option, or a value no run could use
// (a zero rate, a port past 65535, ...), is a usage error naming the option and the value; exit 2
// and nothing written or sent. Also the data errors these commands add: the legacy importer's
// culprits escaped and cut, a TRC's CameraRate that is not positive, a glTF model's error naming
// the file.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "romface/romface.h"
#include "run_process.h"
#include "sample_data.h"
#include "temp_dir.h"

using romface_test::ProcessResult;
using romface_test::run_process;
using romface_test::kSampleJawTrc;
using romface_test::kSampleMapping;

namespace {

const romface_test::TempDir kTemp("cli_usage");  // per process: cases run in parallel
const std::string kCommands =
    "inspect, convert, clean, profile, bake, report, stream, record, mapping, version";

std::string cli() { return romface_test::cli_command(); }
std::string q(const std::string& path) { return "'" + path + "'"; }

std::string write_file(const std::string& name, const std::string& bytes) {
  const std::string path = kTemp.file(name);
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  REQUIRE(out.good());
  return path;
}

// A two-frame, one-marker TRC with these DataRate and CameraRate values, its second frame at
// `second_time` seconds.
std::string tiny_trc(const std::string& data_rate, const std::string& camera_rate,
                     const std::string& second_time = "0.5") {
  return "PathFileType\t4\t(X/Y/Z)\ttiny.trc\n"
         "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n" +
         data_rate + "\t" + camera_rate +
         "\t2\t1\tmm\n"
         "Frame#\tTime\tChin\t\t\n"
         "\t\tX1\tY1\tZ1\n"
         "\n"
         "1\t0\t1.5\t2.5\t3.5\n"
         "2\t" +
         second_time + "\t1.6\t2.6\t3.6\n";
}

ProcessResult usage_error(const std::string& args) {
  const ProcessResult r = run_process(cli() + " " + args);
  INFO("romface " << args << "\n" << r.err);
  CHECK(r.exit_code == 2);
  CHECK(r.out.empty());
  return r;
}

// Whether `text` is UTF-8 without control characters (C0, DEL, C1) or bidirectional overrides:
// a line a terminal shows as it is.
bool shows_as_text(const std::string& text) {
  for (std::size_t at = 0; at < text.size();) {
    const auto byte = [&](std::size_t i) { return uint32_t(static_cast<unsigned char>(text[i])); };
    const uint32_t lead = byte(at);
    const std::size_t length = lead < 0x80 ? 1 : lead >= 0xF0 ? 4 : lead >= 0xE0 ? 3 : 2;
    if ((lead >= 0x80 && lead < 0xC2) || lead > 0xF4 || at + length > text.size()) return false;
    uint32_t point = length == 1 ? lead : lead & (0x7Fu >> length);
    for (std::size_t i = 1; i < length; ++i) {
      if ((byte(at + i) & 0xC0) != 0x80) return false;
      point = (point << 6) | (byte(at + i) & 0x3F);
    }
    if (point < 0x20 || (point >= 0x7F && point <= 0x9F) || (point >= 0x202A && point <= 0x202E))
      return false;
    at += length;
  }
  return true;
}

const std::string kLegacyHeader =
    "BoneNames\tMarkerNames\tPositional\tRotational\tminX\tmaxX\tminY\tmaxY\tminZ\tmaxZ\n";

}  // namespace

TEST_CASE("usage: an unknown command is named with the closest command") {
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {
           Case{"inspekt x.trc", "romface: unknown command \"inspekt\" (did you mean \"inspect\"?)"},
           Case{"bak", "romface: unknown command \"bak\" (did you mean \"bake\"?)"},
           Case{"--threads 2 --sync profil", "romface: unknown command \"profil\" (did you mean \"profile\"?)"},
           Case{"mapping chek m.json", "romface mapping: unknown command \"chek\" (did you mean \"check\"?)"},
           Case{"mapping imprt", "romface mapping: unknown command \"imprt\" (did you mean \"import\"?)"},
           Case{"frobnicate", "romface: unknown command \"frobnicate\" (the commands: " + kCommands + ")"},
           Case{"mapping bake", "romface mapping: unknown command \"bake\" (the commands: import, check, limits, attach, suggest)"},
           Case{"", "romface: give a command: " + kCommands + " (see romface --help)"},
           Case{"mapping", "romface mapping: give a command: import, check, limits, attach, suggest (see romface mapping --help)"},
       })
    CHECK(usage_error(c.args).err == c.message + "\n");
}

// main.cpp sets up only the commands of the command word it finds after the global flags; the
// command line must work the same as with every command set up.
TEST_CASE("usage: the command word is found after the global flags, and --help still lists every command") {
  for (const std::string& flags : {std::string(""), std::string("--threads 1 "),
                                   std::string("--threads=2 --sync "), std::string("--sync ")}) {
    const ProcessResult version = run_process(cli() + " " + flags + "version");
    INFO(flags << "version: " << version.err);
    CHECK(version.exit_code == 0);
    CHECK(version.out.rfind("romface ", 0) == 0);
    const ProcessResult inspect = run_process(cli() + " " + flags + "inspect " + q(kSampleJawTrc));
    INFO(flags << "inspect: " << inspect.err);
    CHECK(inspect.exit_code == 0);
    CHECK(inspect.out.find("frames   1590") != std::string::npos);
  }
  // A flag the command owns after its word, and global flags after the command word.
  const ProcessResult after = run_process(cli() + " inspect " + q(kSampleJawTrc) + " --threads 1");
  CHECK(after.exit_code == 0);
  for (const std::string& args : {std::string("--help"), std::string("--threads 1 --help")}) {
    const ProcessResult help = run_process(cli() + " " + args);
    INFO(args << ": " << help.err);
    CHECK(help.exit_code == 0);
    for (const char* command : {"inspect", "convert", "clean", "profile", "bake", "report",
                                "stream", "record", "mapping", "version"})
      CHECK(help.out.find(std::string("\n  ") + command) != std::string::npos);
  }
  // `mapping` sets up its four commands only: they are all there.
  const ProcessResult mapping = run_process(cli() + " mapping --help");
  CHECK(mapping.exit_code == 0);
  for (const char* command : {"import", "check", "limits", "suggest"})
    CHECK(mapping.out.find(std::string("\n  ") + command) != std::string::npos);
}

TEST_CASE("usage: the suggestions are the runtime's (romface_suggest_name)") {
  const char* const commands[] = {"inspect", "convert", "clean", "profile", "bake",
                                  "report",  "stream",  "record", "mapping", "version"};
  for (const char* typo : {"inspekt", "bak", "profil", "strem", "recrod", "xyzzy"}) {
    const int32_t best = romface_suggest_name(typo, commands, 10);
    const std::string expected =
        best < 0 ? "romface: unknown command \"" + std::string(typo) + "\" (the commands: " +
                       kCommands + ")\n"
                 : "romface: unknown command \"" + std::string(typo) + "\" (did you mean \"" +
                       commands[best] + "\"?)\n";
    CHECK(usage_error(typo).err == expected);
  }
}

TEST_CASE("usage: an unknown option is named with the closest option of its command") {
  struct Case {
    std::string args, message;
  };
  for (const Case& c : {
           Case{"--hepl", "romface: unknown option \"--hepl\" (did you mean \"--help\"?)"},
           Case{"inspect " + q(kSampleJawTrc) + " --jsn",
                "romface inspect: unknown option \"--jsn\" (did you mean \"--json\"?)"},
           Case{"inspect --jsn=1 " + q(kSampleJawTrc),
                "romface inspect: unknown option \"--jsn\" (did you mean \"--json\"?)"},
           Case{"mapping check m.json --jsn",
                "romface mapping check: unknown option \"--jsn\" (did you mean \"--json\"?)"},
           Case{"mapping import a.txt -o b.json --hepl",
                "romface mapping import: unknown option \"--hepl\" (did you mean \"--help\"?)"},
           // The global options may follow the command: they are candidates too.
           Case{"clean " + q(kSampleJawTrc) + " -o x.trc --sycn",
                "romface clean: unknown option \"--sycn\" (did you mean \"--sync\"?)"},
           Case{"clean " + q(kSampleJawTrc) + " -o x.trc --max-gapp 3",
                "romface clean: unknown option \"--max-gapp\" (did you mean \"--max-gap\"?)"},
           // An option's value is not taken for a command or an option.
           Case{"stream " + q(kSampleJawTrc) + " --start -1 --to 127.0.0.1:9 --lop",
                "romface stream: unknown option \"--lop\" (did you mean \"--loop\"?)"},
           Case{"inspect " + q(kSampleJawTrc) + " --frobnicate",
                "romface inspect: unknown option \"--frobnicate\" (see romface inspect --help)"},
           Case{"inspect " + q(kSampleJawTrc) + " -x",
                "romface inspect: unknown option \"-x\" (did you mean \"-h\"?)"},
           Case{"inspect " + q(kSampleJawTrc) + " -xyz",
                "romface inspect: unknown option \"-x\" (did you mean \"-h\"?)"},
       })
    CHECK(usage_error(c.args).err == c.message + "\n");
}

TEST_CASE("usage: CLI11's own errors name the command and point at its --help") {
  CHECK(usage_error("inspect").err == "romface inspect: take is required (see romface inspect --help)\n");
  CHECK(usage_error("mapping check m.json").err ==
        "romface mapping check: --model is required (see romface mapping check --help)\n");
  // --help itself still works, with a typo nowhere.
  const ProcessResult help = run_process(cli() + " mapping check --help");
  CHECK(help.exit_code == 0);
  CHECK(help.out.find("--json") != std::string::npos);
}

TEST_CASE("usage: numbers that do not fit, and impossible values, name the option and value") {
  const std::string out = kTemp.file("never.trc");
  const std::string jaw = q(kSampleJawTrc);
  const std::string to = " --to 127.0.0.1:9";
  const std::string listen = "record --listen 127.0.0.1:0 -o " + q(out);
  const std::string limits = "mapping limits m.json --model m.glb --clip 0 -o " + q(out);
  const std::string whole = "is out of range: expected a whole number from ";
  struct Case {
    std::string args, command, message;
  };
  for (const Case& c : {
           Case{"clean " + jaw + " -o " + q(out) + " --max-gap 99999999999999999999", "clean",
                "--max-gap: 99999999999999999999 " + whole + "0 to 2147483647"},
           Case{"clean " + jaw + " -o " + q(out) + " --max-gap -3", "clean",
                "--max-gap: -3 " + whole + "0 to 2147483647"},
           Case{"clean " + jaw + " -o " + q(out) + " --max-gap 0x10", "clean",
                "--max-gap: \"0x10\" is not a whole number (expected 0 to 2147483647)"},
           Case{"clean " + jaw + " -o " + q(out) + " --max-gap 3.5", "clean",
                "--max-gap: \"3.5\" is not a whole number (expected 0 to 2147483647)"},
           Case{"clean " + jaw + " -o " + q(out) + " --cutoff -0.5", "clean",
                "--cutoff: -0.5 is out of range: expected a number from 0 to 1e+06"},
           Case{"clean " + jaw + " -o " + q(out) + " --cutoff 1e999", "clean",
                "--cutoff: 1e999 is out of range: expected a number from 0 to 1e+06"},
           Case{"clean " + jaw + " -o " + q(out) + " --cutoff inf", "clean",
                "--cutoff: \"inf\" is not a number (expected one from 0 to 1e+06)"},
           Case{"clean " + jaw + " -o " + q(out) + " --cutoff 6 --order 13", "clean",
                "--order: 13 " + whole + "1 to 12"},
           Case{"clean " + jaw + " -o " + q(out) + " --decimals 13", "clean",
                "--decimals: 13 " + whole + "0 to 12"},
           Case{"clean " + jaw + " -o " + q(out) + " --rest-frame 99999999999999999999", "clean",
                "--rest-frame: 99999999999999999999 " + whole + "0 to 2147483647"},
           Case{"profile " + jaw + " -o " + q(out) + " --decimals -1", "profile",
                "--decimals: -1 " + whole + "0 to 12"},
           Case{"convert " + jaw + " -o " + q(out) + " --decimals 99999999999999999999", "convert",
                "--decimals: 99999999999999999999 " + whole + "0 to 12"},
           Case{"stream " + jaw + to + " --rate 0", "stream",
                "--rate: 0 is out of range: expected a number from 1 to 100000"},
           Case{"stream " + jaw + to + " --rate -5", "stream",
                "--rate: -5 is out of range: expected a number from 1 to 100000"},
           Case{"stream " + jaw + to + " --rate nan", "stream",
                "--rate: \"nan\" is not a number (expected one from 1 to 100000)"},
           Case{"stream " + jaw + to + " --frames 0", "stream",
                "--frames: 0 " + whole + "1 to 2147483647"},
           Case{"stream " + jaw + to + " --loop --frames 99999999999999999999", "stream",
                "--frames: 99999999999999999999 " + whole + "1 to 2147483647"},
           Case{"stream " + jaw + to + " --end 99999999999999999999", "stream",
                "--end: 99999999999999999999 " + whole + "0 to 2147483647"},
           Case{"stream " + jaw + to + " --names-every 0", "stream",
                "--names-every: 0 is out of range: expected a number above 0 and at most 3600"},
           Case{"stream " + jaw + " --natnet-server --command-port 70000", "stream",
                "--command-port: 70000 " + whole + "0 to 65535"},
           Case{"stream " + jaw + " --natnet-server --data-port -1", "stream",
                "--data-port: -1 " + whole + "0 to 65535"},
           Case{listen + " --frames 0", "record", "--frames: 0 " + whole + "1 to 2147483647"},
           Case{listen + " --seconds 0", "record",
                "--seconds: 0 is out of range: expected a number above 0 and at most 86400"},
           Case{listen + " --seconds 1e999", "record",
                "--seconds: 1e999 is out of range: expected a number above 0 and at most 86400"},
           Case{listen + " --frames 5 --timeout 90000", "record",
                "--timeout: 90000 is out of range: expected a number above 0 and at most 86400"},
           Case{"record --natnet 127.0.0.1 --multicast 239.255.42.99 --data-port 65536 --frames 5 -o " +
                    q(out),
                "record", "--data-port: 65536 " + whole + "1 to 65535"},
           Case{limits + " --margin -1", "mapping limits",
                "--margin: -1 is out of range: expected a number from 0 to 1000"},
           Case{limits + " --rate 0", "mapping limits",
                "--rate: 0 is out of range: expected a number above 0 and at most 10000"},
           Case{limits + " --rate 1e300", "mapping limits",
                "--rate: 1e300 is out of range: expected a number above 0 and at most 10000"},
           Case{"--threads 65 inspect " + jaw, "inspect", "--threads: 65 " + whole + "0 to 64"},
       }) {
    const ProcessResult r = usage_error(c.args);
    CHECK(r.err == "romface " + c.command + ": " + c.message + " (see romface " + c.command +
                       " --help)\n");
    CHECK_FALSE(std::filesystem::exists(out));
  }
  // Checked after parsing, as a pair: the same words, without the pointer to --help.
  CHECK(usage_error("clean " + jaw + " -o " + q(out) + " --rest-range 0:99999999999999999999").err ==
        "romface clean: --rest-range \"0:99999999999999999999\": expected A:B, two 0-based frame "
        "numbers up to 2147483647 (e.g. 0:59)\n");
}

TEST_CASE("usage: leading zeros are decimal, not CLI11's octal") {
  const std::string out = kTemp.file("zeros.trc");
  const ProcessResult r =
      run_process(cli() + " clean " + q(kSampleJawTrc) + " -o " + q(out) + " --max-gap 010 --json");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(nlohmann::json::parse(r.out).at("gap_fill").at("max_gap") == 10);  // CLI11 alone: 8
}

TEST_CASE("stream: a take whose rate no stream is sent at is a data error unless --rate") {
  const std::string slow = write_file("slow.trc", tiny_trc("0.5", "0.5", "2"));
  const ProcessResult r = run_process(cli() + " stream " + q(slow) + " --to 127.0.0.1:9");
  CHECK(r.exit_code == 1);
  CHECK(r.err == "romface stream: " + slow +
                     ": the take's rate 0.5 Hz is not one to stream at (1 to 100000 Hz); give "
                     "--rate\n");
  CHECK(r.out.empty());
  const ProcessResult paced =
      run_process(cli() + " stream " + q(slow) + " --to 127.0.0.1:9 --rate 1000");
  INFO(paced.err);
  CHECK(paced.exit_code == 0);
  CHECK(paced.out.find("sending 2 frames from 0 to 127.0.0.1:9 at 1000 Hz") != std::string::npos);
}

TEST_CASE("TRC: a CameraRate or DataRate that is not positive or above 1 MHz is refused with file:line:column") {
  struct Case {
    std::string data_rate, camera_rate, message;
  };
  for (const Case& c : {Case{"60", "0", "3:4: CameraRate must be positive"},
                        Case{"60", "-60", "3:4: CameraRate must be positive"},
                        Case{"-60", "60", "3:1: DataRate must be positive"},
                        Case{"0", "60", "3:1: DataRate must be positive"},
                        Case{"1e300", "60",
                             "3:1: DataRate 1e300 Hz is above 1000000 Hz, the take readers' limit "
                             "for a frame rate"},
                        Case{"60", "1000001",
                             "3:4: CameraRate 1000001 Hz is above 1000000 Hz, the take readers' "
                             "limit for a frame rate"}}) {
    const std::string path = write_file("rate.trc", tiny_trc(c.data_rate, c.camera_rate));
    const ProcessResult r = run_process(cli() + " inspect " + q(path));
    INFO(c.data_rate << " " << c.camera_rate);
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface inspect: " + path + ":" + c.message + "\n");
  }
  const std::string good = write_file("good.trc", tiny_trc("2", "120"));
  CHECK(run_process(cli() + " inspect " + q(good)).exit_code == 0);
  const std::string fastest = write_file("fastest.trc", tiny_trc("1000000", "1e6"));
  CHECK(run_process(cli() + " inspect " + q(fastest)).exit_code == 0);
}

TEST_CASE("mapping import: unprintable bytes in a culprit are escaped, long culprits cut") {
  const std::string out = kTemp.file("never.mapping.json");
  const auto import_error = [&](const std::string& name, const std::string& body) {
    const std::string path = write_file(name, kLegacyHeader + body);
    const ProcessResult r =
        run_process(cli() + " mapping import " + q(path) + " -o " + q(out));
    CHECK(r.exit_code == 1);
    CHECK_FALSE(std::filesystem::exists(out));
    return std::make_pair(path, r.err);
  };
  SECTION("a terminal escape and a bell in a flag") {
    const auto [path, err] =
        import_error("escape.txt", "LB\x1b[31mrow\tM\tmaybe\a\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err == "romface mapping import: " + path +
                     ":2:3: BoneNames \"LB\\x1b[31mrow\" holds the byte 0x1B: a name is UTF-8 "
                     "text without control characters\n");
  }
  SECTION("a flag that is not true or false") {
    const auto [path, err] = import_error("flag.txt", "LBrow\tM\tmaybe\a\"\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err == "romface mapping import: " + path +
                     ":2:9: Positional of bone \"LBrow\" is \"maybe\\x07\\x22\": expected true or "
                     "false\n");
  }
  SECTION("a name that is not UTF-8, at its byte's column") {
    const auto [path, err] = import_error("latin1.txt", "LBrow\tKiefer_\xf6\ttrue\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err == "romface mapping import: " + path +
                     ":2:14: MarkerNames \"Kiefer_\\xf6\" holds the byte 0xF6: a name is UTF-8 text "
                     "without control characters\n");
  }
  SECTION("a bidirectional override, which would reorder the line on a terminal") {
    const auto [path, err] =
        import_error("bidi.txt", "LBrow\tM\xe2\x80\xaek\ttrue\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err == "romface mapping import: " + path +
                     ":2:8: MarkerNames \"M\\xe2\\x80\\xaek\" holds the byte 0xE2: a name is UTF-8 "
                     "text without control characters\n");
  }
  SECTION("the fuzzers' finds: a name that is not UTF-8, an empty bone name") {
    const std::string dir = std::string(ROMFACE_TEST_DATA_DIR) + "/fuzz-regressions/";
    ProcessResult r = run_process(cli() + " mapping import " +
                                  q(dir + "legacy_mapping_invalid_utf8_bone.txt") + " -o " + q(out));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface mapping import: " + dir +
                       "legacy_mapping_invalid_utf8_bone.txt:1:5: BoneNames \"Bone\\xff\" holds the byte "
                       "0xFF: a name is UTF-8 text without control characters\n");
    r = run_process(cli() + " mapping import " + q(dir + "legacy_mapping_empty_bone.txt") +
                    " -o " + q(out));
    CHECK(r.exit_code == 1);
    CHECK(r.err == "romface mapping import: " + dir +
                       "legacy_mapping_empty_bone.txt:1:1: BoneNames is empty: every bone line "
                       "names a bone and its marker\n");
    CHECK_FALSE(std::filesystem::exists(out));
  }
  SECTION("a long culprit is cut after 64 characters") {
    const std::string flag(300, 'y');
    const auto [path, err] = import_error("long.txt", "LBrow\tM\t" + flag + "\tfalse\t0\t1\t0\t1\t0\t1\n");
    CHECK(err == "romface mapping import: " + path + ":2:9: Positional of bone \"LBrow\" is \"" +
                     flag.substr(0, 64) + "...\": expected true or false\n");
  }
  SECTION("random bytes: one short printable line") {
    std::mt19937 random(12);
    std::string junk(3000, '\0');
    for (char& c : junk) c = static_cast<char>(random() & 0xff);
    const std::string path = write_file("junk.txt", junk);
    const ProcessResult r = run_process(cli() + " mapping import " + q(path) + " -o " + q(out));
    INFO(r.err);
    CHECK(r.exit_code == 1);
    CHECK(r.err.rfind("romface mapping import: " + path + ":", 0) == 0);
    CHECK(r.err.size() < path.size() + 600);
    REQUIRE_FALSE(r.err.empty());
    CHECK(r.err.back() == '\n');
    CHECK(shows_as_text(r.err.substr(0, r.err.size() - 1)));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  SECTION("UTF-8 names are names") {
    const std::string path =
        write_file("utf8.txt", kLegacyHeader + "Kiefer_\xc3\xb6\tM\ttrue\tfalse\t0\t1\t0\t1\t0\t1\n");
    const std::string written = kTemp.file("utf8.mapping.json");
    const ProcessResult r =
        run_process(cli() + " mapping import " + q(path) + " -o " + q(written));
    INFO(r.err);
    CHECK(r.exit_code == 0);
    std::ifstream in(written, std::ios::binary);
    const nlohmann::json mapping = nlohmann::json::parse(in);
    CHECK(mapping.at("bones").at(0).at("bone") == "Kiefer_\xc3\xb6");
  }
  SECTION("--name must be UTF-8 text") {
    const std::string path = write_file("named.txt", kLegacyHeader + "LBrow\tM\ttrue\tfalse\t0\t1\t0\t1\t0\t1\n");
    const ProcessResult r = run_process(cli() + " mapping import " + q(path) + " -o " + q(out) +
                                        " --name $(printf 'a\\377b')");
    CHECK(r.exit_code == 2);
    CHECK(r.err == "romface mapping import: --name \"a\\xffb\": a name is UTF-8 text without "
                   "control characters\n");
    CHECK_FALSE(std::filesystem::exists(out));
  }
}

TEST_CASE("glTF: a model tinygltf cannot read is a data error naming the file") {
  const std::string mapping = kSampleMapping;
  const std::string model = write_file("broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
  const std::string out = kTemp.file("never.json");
  for (const std::string& command :
       {"mapping check " + q(mapping) + " --model " + q(model),
        "mapping limits " + q(mapping) + " --model " + q(model) + " --clip 0 -o " + q(out)}) {
    const ProcessResult r = run_process(cli() + " " + command);
    INFO(command << "\n" << r.err);
    CHECK(r.exit_code == 1);
    const std::string name = command.substr(0, command.find(" '"));
    CHECK(r.err.rfind("romface " + name + ": " + model + ": ", 0) == 0);
    CHECK_FALSE(std::filesystem::exists(out));
  }
}
