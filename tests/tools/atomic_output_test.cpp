// SPDX-License-Identifier: MPL-2.0
/// @file atomic_output_test.cpp
/// @brief Issue [R] 6: a command interrupted by SIGINT or SIGTERM — while it computes, or while
/// it writes its output — leaves at the output path either the file that was there before or
/// nothing, never a partial file, and removes its temporary file (`.<name>.tmp.<pid>`, see
/// io/detail/atomic_file.h).
///
/// The write window is hit on purpose: the test watches the output folder with inotify and sends
/// the signal when the temporary file appears (and a few milliseconds later), besides sending it
/// after fixed delays.
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "io/read_png.h"
#include "io/synthetic.h"
#include "io/write.h"
#include "tests/support/test_data.h"
#include "tests/tools/cli_runner.h"
#include "voxel/crust_io.h"

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>
#include <stdexcept>
#include <algorithm>
#include <string>
#include <thread>
#include <vector>

#include <poll.h>
#include <sys/inotify.h>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using quadcrust::test::describe;
using quadcrust::test::listDir;
using quadcrust::test::readFile;
using quadcrust::test::tempDir;

namespace {

/// A torus of 256×128 quads split into 65536 triangles: big enough that writing its distance
/// .ply takes several milliseconds, small enough that a whole run stays near a second.
const std::string& bigInput()
{
    static const std::string path = [] {
        const std::string p = tempDir() + "/atomic_torus.ply";
        quadcrust::io::writePly(p, quadcrust::io::makeTorus(1.0, 0.3, 256, 128));
        return p;
    }();
    return path;
}

/// A small torus (24×12 quads) for `layout`, whose stage 1 and 2 grow fast with the face count.
const std::string& smallInput()
{
    static const std::string path = [] {
        const std::string p = tempDir() + "/atomic_small_torus.ply";
        quadcrust::io::writePly(p, quadcrust::io::makeTorus(1.0, 0.4, 24, 12));
        return p;
    }();
    return path;
}

/// A 4×4 decal image for `decal`.
const std::string& decalImage()
{
    static const std::string path = [] {
        const std::string p = tempDir() + "/atomic_decal.png";
        quadcrust::io::writePng(p, quadcrust::io::Image(4, 4, 0xd04080ffu));
        return p;
    }();
    return path;
}

/// When the signal is sent.
struct Trigger {
    std::string name;
    double delaySeconds;  ///< after start, or after the temporary file appeared
    bool onTempFile;      ///< wait for the temporary file first
};

const std::vector<Trigger> kTriggers = {
    {"at_start", 0.0, false},          {"after_50ms", 0.05, false},     {"after_300ms", 0.3, false},
    {"after_1s", 1.0, false},          {"on_temp_file", 0.0, true},     {"temp_file_plus_2ms", 0.002, true},
    {"temp_file_plus_10ms", 0.010, true},
};

/// One run: when the signal is sent, which one, and whether an old output is there first.
struct RunSpec {
    const Trigger* trigger;
    int sig; ///< 0: none (kill(pid, 0) sends nothing), the run must finish
    bool hadPrevious;
};

const Trigger& triggerNamed(const std::string& name)
{
    for (const Trigger& t : kTriggers)
        if (t.name == name) return t;
    throw std::logic_error("no trigger " + name);
}

/// Every trigger × both signals × with and without an old file.
std::vector<RunSpec> allRuns()
{
    std::vector<RunSpec> runs;
    for (const bool hadPrevious : {true, false})
        for (const Trigger& trig : kTriggers)
            for (const int sig : {SIGINT, SIGTERM}) runs.push_back({&trig, sig, hadPrevious});
    return runs;
}

/// For commands whose every run costs about a second: three interrupted runs that still cover
/// both signals in the write window, an interrupt while computing and both starting states, and
/// one uninterrupted run, which checks that the row's completeness check accepts a finished output.
std::vector<RunSpec> fewRuns()
{
    return {{&triggerNamed("at_start"), 0, false},
            {&triggerNamed("after_50ms"), SIGTERM, true},
            {&triggerNamed("on_temp_file"), SIGINT, true},
            {&triggerNamed("temp_file_plus_2ms"), SIGTERM, false}};
}

/// One interrupted run's outcome.
struct Interrupted {
    quadcrust::test::ChildStatus status;
    bool tempExistedAtSignal = false;
};

/// Starts @p args, sends @p sig per @p trig, waits for the end.
Interrupted runAndInterrupt(const std::vector<std::string>& args, const std::string& outDir,
                            const std::string& outName, const Trigger& trig, int sig,
                            const std::string& capDir)
{
    Interrupted res;
    const int in = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    EXPECT_GE(in, 0);
    ::inotify_add_watch(in, outDir.c_str(), IN_CREATE);
    const auto child = quadcrust::test::spawnCli(args, capDir);
    const std::string tmpPrefix = "." + outName + ".tmp.";
    std::string tmpPath = outDir + "/" + tmpPrefix + std::to_string(child.pid);

    const auto stillRunning = [&] {
        siginfo_t info{};
        info.si_pid = 0;
        return ::waitid(P_PID, id_t(child.pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
    };
    bool fire = true;
    if (trig.onTempFile) {
        fire = false;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
        while (!fire && stillRunning() && std::chrono::steady_clock::now() < deadline) {
            pollfd p{in, POLLIN, 0};
            if (::poll(&p, 1, 5) <= 0) continue;
            alignas(inotify_event) char buf[4096];
            const ssize_t n = ::read(in, buf, sizeof buf);
            for (ssize_t off = 0; off < n;) {
                const auto* e = reinterpret_cast<const inotify_event*>(buf + off);
                if (e->len && std::string(e->name).rfind(tmpPrefix, 0) == 0) fire = true;
                off += ssize_t(sizeof(inotify_event) + e->len);
            }
        }
    }
    if (trig.delaySeconds > 0) std::this_thread::sleep_for(std::chrono::duration<double>(trig.delaySeconds));
    if (fire) {
        res.tempExistedAtSignal = fs::exists(tmpPath);
        ::kill(child.pid, sig);
    }
    res.status = quadcrust::test::waitCli(child, 120);
    ::close(in);
    std::error_code ec;
    fs::remove(child.outPath, ec);
    fs::remove(child.errPath, ec);
    return res;
}

/// A command that writes a large output and a check that its output is complete.
struct BigCommand {
    std::string name;
    std::vector<std::string> args; ///< "{in}", "{small}", "{png}", "{out}", "{side}" (a second output,
                                   ///< in a folder of its own) substituted
    std::string outName;
    std::function<bool(const std::string& path)> complete;
    bool fewRuns = false;         ///< fewRuns() instead of allRuns()
    bool expectMidWrite = true;   ///< the output is big enough that a signal lands while it is written
};

/// A PLY with the vertices and faces of bigInput() (and per-vertex values or colours).
bool completeVertexPly(const std::string& path)
{
    try {
        const auto g = quadcrust::io::read(path);
        const auto ref = quadcrust::io::read(bigInput());
        return g.vertexCount() == ref.vertexCount() && g.faceCount() == ref.faceCount();
    } catch (const std::exception&) {
        return false;
    }
}

/// The 1000×1000 picture of the `render` row.
bool completePng(const std::string& path)
{
    try {
        const auto img = quadcrust::io::readPng(path);
        return img.width == 1000 && img.height == 1000;
    } catch (const std::exception&) {
        return false;
    }
}

/// `layout` OBJ: the header line first, the `loops` object (the last one) present, a whole
/// last line.
bool completeLayoutObj(const std::string& path)
{
    const std::string t = readFile(path);
    return t.rfind("# quadcrust layout", 0) == 0 && t.find("\no loops\n") != std::string::npos && t.back() == '\n';
}

/// `layout --param` OBJ: the header line first, `vt` lines, then the `f v/vt` lines that end the
/// file — one per three `vt` (one `vt` per face corner) — and a whole last line.
/// `layout --quads` OBJ: its header, as many `f` lines with four indices as the header's quad
/// count, `f` last, a final newline.
bool completeQuadObj(const std::string& path)
{
    const std::string t = readFile(path);
    if (t.rfind("# quadcrust layout: semi-regular quad mesh", 0) != 0 || t.back() != '\n') return false;
    const std::size_t at = t.find(" vertices, ");
    if (at == std::string::npos) return false;
    const std::size_t claimed = std::stoul(t.substr(at + 11));
    std::size_t f = 0;
    char lastKind = 0;
    for (std::size_t pos = 0; pos < t.size();) {
        const std::size_t end = t.find('\n', pos);
        const std::string line = t.substr(pos, end - pos);
        if (line.rfind("f ", 0) == 0) {
            if (std::count(line.begin(), line.end(), ' ') != 4) return false;
            ++f, lastKind = 'f';
        } else if (line.rfind("v ", 0) == 0) lastKind = 'v';
        pos = end + 1;
    }
    return f > 0 && f == claimed && lastKind == 'f';
}

bool completeParamObj(const std::string& path)
{
    const std::string t = readFile(path);
    if (t.rfind("# quadcrust layout: layout-constrained aligned parameterisation", 0) != 0 || t.back() != '\n')
        return false;
    std::size_t vt = 0, f = 0;
    char lastKind = 0;
    for (std::size_t at = 0; at < t.size();) {
        const std::size_t end = t.find('\n', at);
        const std::string line = t.substr(at, end - at);
        if (line.rfind("vt ", 0) == 0) ++vt, lastKind = 't';
        else if (line.rfind("f ", 0) == 0) ++f, lastKind = 'f';
        else if (line.rfind("v ", 0) == 0) lastKind = 'v';
        at = end + 1;
    }
    return f > 0 && vt == 3 * f && lastKind == 'f';
}

/// `path` OBJ: vertex lines, then the one `l` element that ends the file.
bool completePathObj(const std::string& path)
{
    const std::string t = readFile(path);
    const auto l = t.rfind("\nl ");
    return t.find("\nv ") != std::string::npos && l != std::string::npos && t.back() == '\n' &&
           t.find("\nv ", l) == std::string::npos;
}

bool completeCrust(const std::string& path)
{
    try {
        return quadcrust::voxel::readCrustVdb(path).crust.solidCount() > 0;
    } catch (const std::exception&) {
        return false;
    }
}

const std::vector<BigCommand> kBigCommands = {
    {"distance_ply",
     {"distance", "{in}", "--domain", "mesh", "--method", "dijkstra", "--source-vertex", "0", "-o", "{out}"},
     "dist.ply", completeVertexPly},
    {"voxelize_vdb", {"voxelize", "{in}", "--resolution", "384", "-o", "{out}"}, "crust.vdb", completeCrust},
    // Each run of the rows below costs about a second, so they take fewRuns(). Points on the
    // torus: (1.3, 0, 0) and (-1.3, 0, 0) lie on its outer equator.
    {"distance_sweep_ply",
     {"distance", "{in}", "--sweep", "--resolution", "64", "--source-vertex", "0", "-o", "{out}"},
     "sweep.ply", completeVertexPly, true},
    {"param_ply", {"param", "{in}", "--resolution", "64", "--center", "1.3,0,0", "-o", "{out}"}, "uv.ply",
     completeVertexPly, true},
    {"decal_ply",
     {"decal", "{in}", "--image", "{png}", "--resolution", "64", "--center", "1.3,0,0", "-o", "{out}"},
     "decal.ply", completeVertexPly, true},
    {"render_png", {"render", "{in}", "--size", "1000,1000", "-o", "{out}"}, "pic.png", completePng, true},
    // Small outputs (a few kB, written in one go): the write window is too short to require a hit.
    {"path_obj", {"path", "{in}", "--resolution", "64", "--from", "1.3,0,0", "--to", "-1.3,0,0", "-o", "{out}"},
     "path.obj", completePathObj, true, false},
    {"layout_obj", {"layout", "{small}", "--stage", "connectivity", "-o", "{out}"}, "layout.obj",
     completeLayoutObj, true, false},
    // Stage 3 (the default) with --param: the parameterisation OBJ is the output watched here;
    // the layout OBJ goes to a folder of its own ("{side}") so that only one file is expected.
    {"layout_param_obj", {"layout", "{small}", "-o", "{side}", "--param", "{out}"}, "param.obj", completeParamObj,
     true, false},
    // The quad mesh, likewise with the layout OBJ beside.
    {"layout_quads_obj", {"layout", "{small}", "-o", "{side}", "--quads", "{out}"}, "quads.obj", completeQuadObj,
     true, false},
};

/// Test names and failure messages show the command's name, not its bytes.
void PrintTo(const BigCommand& c, std::ostream* os) { *os << c.name; }

class AtomicOutput : public ::testing::TestWithParam<BigCommand> {};

TEST_P(AtomicOutput, InterruptedRunsLeaveTheOldFileOrNothing)
{
    const BigCommand& cmd = GetParam();
    const std::string root = tempDir() + "/atomic_" + cmd.name;
    const std::string outDir = root + "/out", capDir = root + "/cap";
    fs::create_directories(outDir);
    fs::create_directories(capDir);
    const std::string out = outDir + "/" + cmd.outName;
    const std::string sideDir = root + "/side";
    fs::create_directories(sideDir);
    std::vector<std::string> args = {"--quiet", "--threads", "1"};
    for (const auto& a : cmd.args)
        args.push_back(a == "{in}"      ? bigInput()
                       : a == "{small}" ? smallInput()
                       : a == "{png}"   ? decalImage()
                       : a == "{out}"   ? out
                       : a == "{side}"  ? sideDir + "/side_" + cmd.outName
                                        : a);
    const std::string previous = "the previous output, which an interrupted run must leave alone\n";

    int killedMidWrite = 0, killed = 0;
    const std::vector<RunSpec> runs = cmd.fewRuns ? fewRuns() : allRuns();
    for (const RunSpec& run : runs) {
        const Trigger& trig = *run.trigger;
        const int sig = run.sig;
        const std::string sigName = sig == SIGINT ? "SIGINT" : sig == SIGTERM ? "SIGTERM" : "no signal";
        SCOPED_TRACE(cmd.name + " " + trig.name + " " + sigName +
                     (run.hadPrevious ? " over an old file" : " with no old file"));
        for (const auto& n : listDir(outDir)) fs::remove_all(outDir + "/" + n);
        if (run.hadPrevious) {
            std::ofstream(out, std::ios::binary) << previous;
        }
        const auto r = runAndInterrupt(args, outDir, cmd.outName, trig, sig, capDir);
        ASSERT_FALSE(r.status.timedOut);
        const bool finished = r.status.exited && r.status.exitCode == 0;
        EXPECT_TRUE(finished || (!r.status.exited && r.status.signal == sig))
            << describe(r.status) << ": a signal must end the run by that signal";
        if (sig == 0) {
            EXPECT_TRUE(finished) << describe(r.status) << ": no signal was sent";
        }
        const std::string now = readFile(out);
        const bool isPrevious = run.hadPrevious && now == previous;
        const bool isNew = fs::exists(out) && !isPrevious && cmd.complete(out);
        if (finished) {
            EXPECT_TRUE(isNew) << "a finished run must leave its complete output";
        } else {
            ++killed;
            if (r.tempExistedAtSignal) ++killedMidWrite;
            // The signal may land after the rename, so a complete new file is fine too.
            if (run.hadPrevious) EXPECT_TRUE(isPrevious || isNew) << "partial or missing output (" << now.size() << " bytes)";
            else EXPECT_TRUE(!fs::exists(out) || isNew) << "partial output (" << now.size() << " bytes)";
        }
        const auto left = listDir(outDir);
        const bool expectFile = run.hadPrevious || isNew;
        EXPECT_EQ(left.size(), expectFile ? 1u : 0u)
            << "temporary file left behind: " << (left.empty() ? "" : left.back());
    }
    // The test exercised what it claims: runs were interrupted, some while the temporary file
    // existed (the write window).
    EXPECT_GT(killed, cmd.fewRuns ? 0 : 8);
    if (cmd.expectMidWrite) {
        EXPECT_GT(killedMidWrite, 0);
    }
    std::printf("[ atomic ] %s: %d runs interrupted, %d of them while writing\n", cmd.name.c_str(), killed,
                killedMidWrite);
}

INSTANTIATE_TEST_SUITE_P(BigOutputs, AtomicOutput, ::testing::ValuesIn(kBigCommands),
                         [](const ::testing::TestParamInfo<BigCommand>& i) { return i.param.name; });

} // namespace
