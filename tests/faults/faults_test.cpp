// What a user is left with when a run folder meets a fault: Ctrl-C and SIGTERM, SIGKILL,
// two commands on one folder at once, a full disk, a read-only folder, a summary.json and a
// run.h5 that do not belong together. Each case drives the netfall binary and asserts the
// exit code, the message (the file and the reason) and the files left in the folder.
// The full-disk and read-only file system cases mount a small tmpfs, which needs root: as
// another user they are skipped, saying so. The chmod 555 case runs netfall as the user
// nobody when it runs as root (root ignores a folder's mode).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "faults/cli.h"

namespace nf {
namespace {

using namespace cli;

const std::string kScenes = std::string(NETFALL_SOURCE_DIR) + "/templates/scenes/";

// kLongGrid cut to `duration` [s] of simulated time.
std::string long_grid(const std::string& duration) {
  std::string s = kLongGrid;
  s.replace(s.find("duration = 100.0"), 16, "duration = " + duration);
  return s;
}

// summary.json of dir, parsed; null when it is missing or not JSON.
nlohmann::json summary_of(const std::string& dir) {
  return nlohmann::json::parse(read_file(dir + "/summary.json"), nullptr, false);
}

std::string status_of(const std::string& dir) {
  const nlohmann::json s = summary_of(dir);
  return s.is_object() && s.contains("status") && s["status"].is_string() ? s["status"].get<std::string>() : "";
}

// A root attribute of dir/run.h5 as h5py reads it (a plain open, as every HDF5 tool does);
// "<error: ...>" when it cannot.
std::string h5py_attr(const std::string& dir, const std::string& name) {
  const std::string py = dir + "/../attr.py", out = dir + "/../attr.txt";
  write_file(py,
             "import sys, h5py\n"
             "with h5py.File(sys.argv[1], 'r') as f:\n"
             "    v = f.attrs[sys.argv[2]]\n"
             "    print(v.decode() if isinstance(v, bytes) else v, end='')\n");
  const int st = std::system(("/usr/bin/python3 " + sh_quote(py) + " " + sh_quote(dir + "/run.h5") + " " +
                              sh_quote(name) + " >" + sh_quote(out) + " 2>&1")
                                 .c_str());
  const std::string text = read_file(out);
  return WIFEXITED(st) && WEXITSTATUS(st) == 0 ? text : "<error: " + text + ">";
}

// True when h5dump (no SWMR) reads the file's whole structure.
bool h5dump_reads(const std::string& h5) {
  const int st = std::system(("h5dump -H " + sh_quote(h5) + " > /dev/null 2>&1").c_str());
  return WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

// A short free fall (26 frames) into out; its files are the "finished run" the cases damage.
void finished_run(const std::string& tmp, const std::string& out) {
  const CmdResult r = netfall(tmp, "run " + sh_quote(kScenes + "free_fall.toml") +
                                       " --quiet --set phase.0.duration=0.05 --out " + sh_quote(out));
  ASSERT_EQ(r.rc, 0) << r.err;
}

// ------------------------------------------------------------------ signals and kills

// SIGINT and SIGTERM end the run at the next step: exit 130 / 143, run.h5 readable and
// summary.json written with status "stopped" and the time reached; the folder is locked
// against a second command meanwhile, naming the holder's pid, and nothing is added to it;
// report on the stopped run writes a dossier that says the run did not complete.
TEST(Faults, SignalsStopTheRunCleanlyAndTheFolderIsLocked) {
  TempDir tmp("nf_faults");
  const std::string scene = tmp.path + "/long.toml", log = tmp.path + "/bg.log";
  write_file(scene, kLongGrid);
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(strsignal(sig));
    const std::string out = tmp.path + "/run_" + std::to_string(sig);
    Background run(log, {"run", scene, "--quiet", "--out", out});
    ASSERT_TRUE(wait_for(out + "/run.h5", "HDF")) << read_file(log);
    // A second command on the same folder is refused, naming the first.
    const CmdResult second = netfall(tmp.path, "run " + sh_quote(scene) + " --quiet --force --out " + sh_quote(out));
    EXPECT_EQ(second.rc, 4) << second.err;
    EXPECT_NE(second.err.find("in use by pid " + std::to_string(run.pid()) + " ("), std::string::npos) << second.err;
    const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
    EXPECT_EQ(rep.rc, 4) << rep.err;
    ::usleep(300000);
    ASSERT_TRUE(run.signal(sig));
    const int st = run.wait_status();
    ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
    EXPECT_EQ(WEXITSTATUS(st), 128 + sig) << read_file(log);
    const nlohmann::json summary = summary_of(out);
    ASSERT_TRUE(summary.is_object()) << read_file(out + "/summary.json").substr(0, 400);
    EXPECT_EQ(summary.value("status", ""), "stopped");
    EXPECT_NE(summary.value("message", "").find("stopped by signal " + std::to_string(sig)), std::string::npos)
        << summary.value("message", "");
    EXPECT_GT(summary.value("simulated_s", 0.0), 0.0) << "the time reached";
    EXPECT_TRUE(fs::exists(out + "/run.xdmf"));
    EXPECT_TRUE(h5dump_reads(out + "/run.h5")) << "run.h5 of a stopped run is closed: every tool reads it";
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_TRUE(e.path().filename() == "run.h5" || e.path().filename() == "run.xdmf" ||
                  e.path().filename() == "summary.json")
          << "unexpected " << e.path();
  }
  // The folder is free again: report writes a dossier that says the run stopped early.
  const std::string out = tmp.path + "/run_" + std::to_string(SIGINT);
  const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
  ASSERT_EQ(rep.rc, 0) << rep.err;
  const std::string html = read_file(out + "/dossier.html");
  EXPECT_NE(html.find("The run did not complete."), std::string::npos);
  EXPECT_NE(html.find("stopped early (stopped)"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/dossier.pdf"));
}

// A second Ctrl-C quits at once (exit 130, whatever the first had written by then); the
// folder it leaves is made whole by recover: run.h5 read by every tool, a summary.json.
TEST(Faults, SecondCtrlCQuitsAtOnceAndRecoverMakesTheFolderWhole) {
  TempDir tmp("nf_faults");
  const std::string scene = tmp.path + "/long.toml", log = tmp.path + "/bg.log", out = tmp.path + "/run";
  write_file(scene, kLongGrid);
  Background run(log, {"run", scene, "--quiet", "--out", out});
  ASSERT_TRUE(wait_for(out + "/run.h5", "HDF")) << read_file(log);
  ::usleep(300000);
  ASSERT_TRUE(run.signal(SIGINT));
  // The second once the first is handled (two pending SIGINTs would count as one).
  ASSERT_TRUE(wait_for(log, "stopping at the next step")) << read_file(log);
  run.signal(SIGINT);
  const int st = run.wait_status();
  ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  EXPECT_EQ(WEXITSTATUS(st), 130) << read_file(log);
  const bool first_finished = fs::exists(out + "/summary.json");
  const CmdResult r = netfall(tmp.path, "recover " + sh_quote(out));
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string status = status_of(out);
  EXPECT_TRUE(first_finished ? status == "stopped" : status == "killed")
      << "status " << status << (first_finished ? " (the first Ctrl-C had written summary.json)" : "");
  EXPECT_TRUE(h5dump_reads(out + "/run.h5"));
  EXPECT_TRUE(fs::exists(out + "/run.xdmf"));
}

// Killed with SIGKILL at random times, a run's folder is made whole by netfall recover:
// run.h5 opens with h5py and h5dump (no SWMR), holds only whole frames, and summary.json
// says "killed".
TEST(Faults, RecoverAfterSigkillAtRandomTimes) {
  TempDir tmp("nf_faults");
  const std::string scene = tmp.path + "/long.toml", log = tmp.path + "/bg.log";
  write_file(scene, kLongGrid);
  std::mt19937 rng(20261218u);
  std::uniform_int_distribution<int> wait_ms(150, 1200);
  const int kills = 20;
  for (int k = 0; k < kills; ++k) {
    const std::string out = tmp.path + "/run_" + std::to_string(k);
    Background run(log, {"run", scene, "--quiet", "--out", out});
    ASSERT_TRUE(wait_for(out + "/run.h5", "HDF")) << read_file(log);
    ::usleep(1000 * wait_ms(rng));
    run.signal(SIGKILL);
    run.wait();
    const CmdResult r = netfall(tmp.path, "recover " + sh_quote(out));
    ASSERT_EQ(r.rc, 0) << "kill " << k << ": " << r.err;
    EXPECT_EQ(status_of(out), "killed") << k;
    EXPECT_EQ(netfall(tmp.path, "recover " + sh_quote(out)).rc, 0) << "a second recover changes nothing";
    EXPECT_TRUE(h5dump_reads(out + "/run.h5")) << "h5dump refuses recovered file " << k;
  }
  // h5py (no SWMR): every frame dataset has the same whole rows, times increase.
  const std::string py = tmp.path + "/check.py";
  write_file(py, R"(import sys, h5py, numpy as np
bad = 0
for d in sys.argv[1:]:
    with h5py.File(d + "/run.h5", "r") as f:
        fr = f["frames"]
        n = {k: fr[k].shape[0] for k in fr}
        t = fr["time"][:]
        if len(set(n.values())) != 1 or len(t) == 0 or not np.all(np.diff(t) > 0) or not np.isfinite(fr["positions"][-1]).all():
            print("bad", d, n); bad += 1
print("checked", len(sys.argv) - 1, "bad", bad)
sys.exit(1 if bad else 0)
)");
  std::string cmd = "/usr/bin/python3 " + sh_quote(py);
  for (int k = 0; k < kills; ++k) cmd += " " + sh_quote(tmp.path + "/run_" + std::to_string(k));
  const int rc = std::system((cmd + " > " + sh_quote(tmp.path + "/py.txt") + " 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0) << read_file(tmp.path + "/py.txt");
}

// A kill between two appends of a frame, made certain: h5py extends the first datasets the
// writer appends (dissipator_elongation, anchor_reaction, energy) by one row and exits
// without closing. recover keeps the whole frames only: every /frames dataset as long as
// /frames/time.
TEST(Faults, RecoverCutsTheFrameAKillLeftHalfWritten) {
  TempDir tmp("nf_faults");
  const std::string out = tmp.path + "/run", py = tmp.path + "/cut_off.py";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));
  write_file(py, R"(import os, sys, h5py
f = h5py.File(sys.argv[1], "r+", libver="latest")
f.swmr_mode = True
for name in ("dissipator_elongation", "anchor_reaction", "energy"):
    d = f["frames"][name]
    d.resize(d.shape[0] + 1, axis=0)
    d.flush()
f.flush()
os._exit(0)  # no close: the file stays marked open by its writer, as after SIGKILL
)");
  const std::string rows = tmp.path + "/rows.py";
  write_file(rows, R"(import sys, h5py
with h5py.File(sys.argv[1], "r") as f:
    print(" ".join("%s=%d" % (k, f["frames"][k].shape[0]) for k in sorted(f["frames"])), end="")
)");
  ASSERT_EQ(run_command(tmp.path, "/usr/bin/python3 " + sh_quote(py) + " " + sh_quote(out + "/run.h5")).rc, 0);
  ASSERT_FALSE(h5dump_reads(out + "/run.h5")) << "the file should be marked open, as after a kill";
  const CmdResult r = netfall(tmp.path, "recover " + sh_quote(out));
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("recovered (it was still marked open by its killed writer), 26 whole frames"), std::string::npos)
      << r.out;
  const CmdResult n = run_command(tmp.path, "/usr/bin/python3 " + sh_quote(rows) + " " + sh_quote(out + "/run.h5"));
  EXPECT_EQ(n.out,
            "anchor_reaction=26 bar_tension=26 body_orientation=26 body_position=26 dissipator_elongation=26 "
            "energy=26 phase=26 positions=26 segment_force=26 time=26")
      << n.err;
  EXPECT_TRUE(h5dump_reads(out + "/run.h5"));
}

// ------------------------------------------------------------------ two commands at once

// Whichever of a and b ends first (at most 60 s; nullptr if neither), and its exit code.
std::pair<Background*, int> first_to_exit(Background& a, Background& b) {
  for (int k = 0; k < 6000; ++k, ::usleep(10000))
    for (Background* p : {&a, &b})
      if (int st = 0; p->poll_status(st)) return {p, Background::exit_code(st)};
  return {nullptr, -1};
}

// Two `run --force` into one folder started together: one runs, the other is refused
// (exit 4) naming the first's pid and leaves the folder alone; render, report, recover and
// compare are refused while it runs; the folder then holds that one run's files (the
// runner is stopped with SIGTERM once the checks are done, so it cannot end before them).
TEST(Faults, TwoRunsIntoOneFolderAtOnce) {
  TempDir tmp("nf_faults");
  const std::string scene = tmp.path + "/grid.toml", out = tmp.path + "/run";
  write_file(scene, kLongGrid);
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));  // an older run for --force to replace
  const std::string old_id = summary_of(out).value("run_id", "");
  Background a(tmp.path + "/a.log", {"run", scene, "--quiet", "--force", "--out", out});
  Background b(tmp.path + "/b.log", {"run", scene, "--quiet", "--force", "--out", out});
  const auto [loser, loser_rc] = first_to_exit(a, b);
  ASSERT_NE(loser, nullptr) << "neither run ended within 60 s";
  // The loser met the lock: the winner holds it, past its signal handlers' set-up.
  Background& winner = loser == &a ? b : a;
  const std::string winner_log = tmp.path + (&winner == &a ? "/a.log" : "/b.log");
  const std::string loser_log = read_file(tmp.path + (&winner == &a ? "/b.log" : "/a.log"));
  const std::string holder = "in use by pid " + std::to_string(winner.pid());
  EXPECT_EQ(loser_rc, 4) << loser_log;
  EXPECT_NE(loser_log.find(out + ": " + holder + " ("), std::string::npos) << loser_log;
  for (const std::string& cmd :
       {"render " + sh_quote(out) + " --quiet", "report " + sh_quote(out), "recover " + sh_quote(out),
        "compare " + sh_quote(out) + " " + sh_quote(out) + " --out " + sh_quote(tmp.path + "/cmp.html")}) {
    const CmdResult r = netfall(tmp.path, cmd);
    EXPECT_EQ(r.rc, 4) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(holder), std::string::npos) << cmd << "\n" << r.err;
  }
  ASSERT_TRUE(winner.signal(SIGTERM));
  const int st = winner.wait_status();
  ASSERT_TRUE(WIFEXITED(st)) << "killed by signal " << (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
  EXPECT_EQ(WEXITSTATUS(st), 128 + SIGTERM) << read_file(winner_log);
  // One run's consistent files: summary.json and run.h5 carry the same ids, the new ones.
  const nlohmann::json s = summary_of(out);
  ASSERT_TRUE(s.is_object()) << read_file(out + "/summary.json");
  EXPECT_EQ(s.value("status", ""), "stopped");
  EXPECT_NE(s.value("run_id", ""), old_id) << "still the older run's summary";
  for (const char* key : {"run_id", "scene_hash"})
    EXPECT_EQ(h5py_attr(out, key), s.value(key, "")) << key << " of run.h5 and summary.json differ";
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(out)) names.insert(e.path().filename().string());
  EXPECT_EQ(names, (std::set<std::string>{"run.h5", "run.xdmf", "summary.json"}));
}

// ------------------------------------------------------------------ full disk, read-only folder

// A tmpfs of `size` (mount's syntax: "2m") at a fresh folder, unmounted at the end of the
// scope, also when the test fails. Root only: error says why it is not mounted.
struct Tmpfs {
  std::string dir, error;
  Tmpfs(const std::string& at, const std::string& size) {
    if (::geteuid() != 0) {
      error = "mounting a tmpfs needs root (running as uid " + std::to_string(::geteuid()) + ")";
      return;
    }
    // In a mount namespace of the test's own, the tmpfs goes with the process even when it
    // is killed before it unmounts (a ctest timeout); netfall, its children, sees it too.
    static const bool own_namespace =
        ::unshare(CLONE_NEWNS) == 0 && ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) == 0;
    (void)own_namespace;
    fs::create_directories(at);
    if (::mount("tmpfs", at.c_str(), "tmpfs", 0, ("size=" + size).c_str()) != 0) {
      error = "mount -t tmpfs -o size=" + size + " " + at + ": " + std::strerror(errno);
      return;
    }
    dir = at;
  }
  // Makes the whole file system read-only (root is not stopped by a folder's mode).
  bool remount_ro() { return ::mount(nullptr, dir.c_str(), nullptr, MS_REMOUNT | MS_RDONLY, nullptr) == 0; }
  ~Tmpfs() {
    if (!dir.empty()) ::umount2(dir.c_str(), MNT_DETACH);
  }
  Tmpfs(const Tmpfs&) = delete;
  Tmpfs& operator=(const Tmpfs&) = delete;
};

#define MOUNT_OR_SKIP(t) \
  if (!(t).error.empty()) GTEST_SKIP() << "not tested, it needs a tmpfs of its own: " << (t).error

// Fills the file system holding dir with dir/ballast until it is full, then frees `leave`
// bytes of it. Returns the ballast's size [bytes].
off_t fill_disk(const std::string& dir, off_t leave = 0) {
  const std::string path = dir + "/ballast";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return -1;
  const std::string block(4096, 'x');
  off_t size = 0;
  for (ssize_t n; (n = ::write(fd, block.data(), block.size())) > 0;) size += n;
  if (leave > 0) {
    size = std::max<off_t>(0, size - leave);
    if (::ftruncate(fd, size) != 0) size = -1;
  }
  ::close(fd);
  return size;
}

// A scene whose run.h5 would need more than the disk has is refused before anything is
// written: exit 4, the need and the room named; the folder holds no run file.
TEST(Faults, FullDiskRefusedUpFront) {
  TempDir tmp("nf_faults");
  Tmpfs disk(tmp.path + "/disk", "2m");
  MOUNT_OR_SKIP(disk);
  const std::string out = disk.dir + "/run";
  const CmdResult r =
      netfall(tmp.path, "run " + sh_quote(kScenes + "barrier_small.toml") + " --quiet --out " + sh_quote(out));
  EXPECT_EQ(r.rc, 4) << r.err;
  EXPECT_NE(r.err.find(out + ": the run needs up to "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(" GB and the disk has "), std::string::npos) << r.err;
  for (const char* f : {"run.h5", "run.xdmf", "summary.json"}) EXPECT_FALSE(fs::exists(out + "/" + f)) << f;
  // With --force over an older run that fits: refused alike, and the older run stays.
  const std::string old = disk.dir + "/old";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, old));
  const auto before = snapshot(old);
  const CmdResult f =
      netfall(tmp.path, "run " + sh_quote(kScenes + "barrier_small.toml") + " --quiet --force --out " + sh_quote(old));
  EXPECT_EQ(f.rc, 4) << f.err;
  EXPECT_NE(f.err.find(old + ": the run needs up to "), std::string::npos) << f.err;
  EXPECT_EQ(what_changed(before, snapshot(old)), "")
      << "a run --force refused for lack of room must leave the older run as it was";
}

// The disk fills while the run writes (another program takes the room the estimate counted
// on): the run ends with an error naming run.h5 and the reason, leaves no summary.json
// claiming completion, and report refuses the folder.
TEST(Faults, DiskFillsDuringTheRun) {
  TempDir tmp("nf_faults");
  Tmpfs disk(tmp.path + "/disk", "96m");
  MOUNT_OR_SKIP(disk);
  const std::string scene = tmp.path + "/grid.toml", out = disk.dir + "/run", log = tmp.path + "/run.log";
  write_file(scene, long_grid("0.4"));  // seconds of writing (31 MB); its estimate fits in the 96 MB
  Background run(log, {"run", scene, "--quiet", "--out", out});
  ASSERT_TRUE(wait_for(out + "/run.h5", "HDF")) << read_file(log);
  ASSERT_GT(fill_disk(disk.dir), 0);
  const int rc = run.wait();
  const std::string err = read_file(log);
  ASSERT_NE(rc, 0) << "the run ended before the disk was full: give it a longer duration (and a larger tmpfs)";
  EXPECT_EQ(rc, 4) << err;
  EXPECT_NE(err.find(out + "/run.h5"), std::string::npos) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_NE(status_of(out), "completed") << "summary.json claims a completed run";
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_TRUE(e.path().filename() == "run.h5" || e.path().filename() == "run.xdmf") << "left behind: " << e.path();
  const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
  EXPECT_EQ(rep.rc, 4) << rep.err;
  EXPECT_NE(rep.err.find(out + "/summary.json: summary not found"), std::string::npos) << rep.err;
  // With room again, recover makes the frames written so far readable, or says it cannot.
  fs::remove(disk.dir + "/ballast");
  const CmdResult rec = netfall(tmp.path, "recover " + sh_quote(out));
  if (rec.rc == 0) {
    EXPECT_TRUE(h5dump_reads(out + "/run.h5")) << rec.out;
    EXPECT_NE(status_of(out), "completed");
    EXPECT_EQ(summary_of(out).value("message", "").find("was killed"), std::string::npos)
        << "the run was not killed: " << summary_of(out).value("message", "");
  } else {
    EXPECT_EQ(rec.rc, 4);
    EXPECT_NE(rec.err.find(out + "/run.h5"), std::string::npos) << rec.err;
  }
}

// report and render into a full disk: exit 4 naming the file and the reason; the run's
// files are unchanged and no temporary file is left.
TEST(Faults, ReportAndRenderIntoAFullDisk) {
  TempDir tmp("nf_faults");
  Tmpfs disk(tmp.path + "/disk", "4m");
  MOUNT_OR_SKIP(disk);
  const std::string out = disk.dir + "/run";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));
  ASSERT_GT(fill_disk(disk.dir), 0);
  const auto before = snapshot(out);
  const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
  EXPECT_EQ(rep.rc, 4) << rep.err;
  EXPECT_NE(rep.err.find(out + "/"), std::string::npos) << rep.err;
  EXPECT_NE(rep.err.find("dossier"), std::string::npos) << rep.err;
  EXPECT_NE(rep.err.find("No space left on device"), std::string::npos) << rep.err;
  EXPECT_EQ(what_changed(before, snapshot(out)), "") << "report left files behind or changed the run";
  const CmdResult ren = netfall(tmp.path, "render " + sh_quote(out) + " --every 25 --size 320x240 --quiet");
  EXPECT_EQ(ren.rc, 4) << ren.err;
  EXPECT_NE(ren.err.find("cannot write " + out + "/"), std::string::npos) << ren.err;
  EXPECT_NE(ren.err.find("disk full"), std::string::npos) << ren.err;
  EXPECT_EQ(what_changed(before, snapshot(out)), "") << "render left files behind or changed the run";
}

// run --force, render and report into a finished run's folder that cannot be written:
// each exit 4 naming the folder or file with `reason`, and the files stay byte for byte.
// as: a command prefix (running netfall as another user), or "".
void refused_in_read_only_folder(const std::string& tmp, const std::string& out, const std::string& reason,
                                 const std::string& as) {
  const auto before = snapshot(out);
  const std::string run = "run " + sh_quote(kScenes + "free_fall.toml") +
                          " --quiet --force --set phase.0.duration=0.05 --out " + sh_quote(out);
  // run last: where it fails to leave the folder alone, the other two still meet the original.
  for (const std::string& args :
       {"render " + sh_quote(out) + " --every 25 --size 320x240 --quiet", "report " + sh_quote(out), run}) {
    const CmdResult r = run_command(tmp, as + sh_quote(NETFALL_BIN) + " " + args);
    EXPECT_EQ(r.rc, 4) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(out), std::string::npos) << args << "\n" << r.err;  // the folder or a file in it
    EXPECT_NE(r.err.find(reason), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(what_changed(before, snapshot(out)), "") << args << " changed the files of the read-only folder";
  }
}

// A finished run on a file system remounted read-only (what root meets: a folder's mode
// does not stop root).
TEST(Faults, ReadOnlyFileSystemIsLeftAsItIs) {
  TempDir tmp("nf_faults");
  Tmpfs disk(tmp.path + "/disk", "4m");
  MOUNT_OR_SKIP(disk);
  const std::string out = disk.dir + "/run";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));
  ASSERT_TRUE(disk.remount_ro()) << std::strerror(errno);
  refused_in_read_only_folder(tmp.path, out, "Read-only file system", "");
}

// A finished run's folder chmod 555 (its files keep their 644): as root, netfall runs as
// the unprivileged user nobody (setpriv), whom the mode stops.
TEST(Faults, FolderWithoutWritePermissionIsLeftAsItIs) {
  TempDir tmp("nf_faults");
  std::string as;
  if (::geteuid() == 0) {
    if (std::system("command -v setpriv > /dev/null 2>&1") != 0)
      GTEST_SKIP() << "as root a folder's mode stops nothing, and setpriv (util-linux) is missing to run as nobody";
    as = "setpriv --reuid=65534 --regid=65534 --clear-groups ";
    // A checkout under a folder nobody cannot enter (/root) leaves nobody without the program.
    if (std::system(
            (as + "test -x " + sh_quote(NETFALL_BIN) + " -a -r " + sh_quote(kScenes + "free_fall.toml")).c_str()) != 0)
      GTEST_SKIP() << "as root a folder's mode stops nothing, and nobody cannot run " << NETFALL_BIN
                   << " from here (a parent folder closed to other users)";
    fs::permissions(tmp.path, fs::perms::all & ~fs::perms::group_write & ~fs::perms::others_write);
  }
  const std::string out = tmp.path + "/run";
  fs::create_directories(out);
  if (::geteuid() == 0 && ::chown(out.c_str(), 65534, 65534) != 0) GTEST_SKIP() << "chown nobody: " << strerror(errno);
  const CmdResult r =
      run_command(tmp.path, as + sh_quote(NETFALL_BIN) + " run " + sh_quote(kScenes + "free_fall.toml") +
                                " --quiet --set phase.0.duration=0.05 --out " + sh_quote(out));
  ASSERT_EQ(r.rc, 0) << r.err;
  fs::permissions(out, fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write,
                  fs::perm_options::remove);
  refused_in_read_only_folder(tmp.path, out, "Permission denied", as);
  fs::permissions(out, fs::perms::owner_all, fs::perm_options::add);
}

// ------------------------------------------------------------------ damaged pairs

// Copies a run folder's files into a fresh folder.
void copy_run(const std::string& from, const std::string& to) {
  fs::create_directories(to);
  for (const char* f : {"run.h5", "run.xdmf", "summary.json"}) fs::copy_file(from + "/" + f, to + "/" + f);
}

// summary.json of one run beside the run.h5 of another: report and compare refuse the pair
// (exit 4), naming the folder and the run ids.
TEST(Faults, SummaryAndRunFileFromTwoRunsAreRefused) {
  TempDir tmp("nf_faults");
  const std::string a = tmp.path + "/a", b = tmp.path + "/b", mixed = tmp.path + "/mixed";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, a));
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, b));
  copy_run(b, mixed);
  fs::copy_file(a + "/summary.json", mixed + "/summary.json", fs::copy_options::overwrite_existing);
  const std::string id_a = summary_of(a).value("run_id", ""), id_b = summary_of(b).value("run_id", "");
  ASSERT_FALSE(id_a.empty());
  ASSERT_NE(id_a, id_b);
  const CmdResult rep = netfall(tmp.path, "report " + sh_quote(mixed));
  EXPECT_EQ(rep.rc, 4) << rep.err;
  EXPECT_NE(rep.err.find(mixed + ": summary.json and run.h5 come from different runs (run_id " + id_a + " against " +
                         id_b + ")"),
            std::string::npos)
      << rep.err;
  EXPECT_FALSE(fs::exists(mixed + "/dossier.html"));
  const CmdResult cmp = netfall(
      tmp.path, "compare " + sh_quote(a) + " " + sh_quote(mixed) + " --out " + sh_quote(tmp.path + "/cmp.html"));
  EXPECT_EQ(cmp.rc, 4) << cmp.err;
  EXPECT_NE(cmp.err.find("come from different runs"), std::string::npos) << cmp.err;
}

// run.h5 cut to half its size: report and render refuse it naming the file; recover either
// makes a readable file of it or says it cannot, naming it.
TEST(Faults, TruncatedRunFile) {
  TempDir tmp("nf_faults");
  const std::string out = tmp.path + "/run", h5 = out + "/run.h5";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));
  fs::resize_file(h5, fs::file_size(h5) / 2);
  for (const std::string& cmd : {"report " + sh_quote(out), "render " + sh_quote(out) + " --quiet"}) {
    const CmdResult r = netfall(tmp.path, cmd);
    EXPECT_EQ(r.rc, 4) << cmd << "\n" << r.err;
    EXPECT_NE(r.err.find(h5), std::string::npos) << cmd << "\n" << r.err;
  }
  const CmdResult rec = netfall(tmp.path, "recover " + sh_quote(out));
  if (rec.rc == 0) {
    EXPECT_TRUE(h5dump_reads(h5)) << "recover says it repaired " << h5 << "\n" << rec.out;
  } else {
    EXPECT_EQ(rec.rc, 4) << rec.err;
    EXPECT_NE(rec.err.find(h5 + ": "), std::string::npos) << rec.err;
  }
}

// summary.json that is not JSON (cut mid-way, or empty): report and compare exit 4 naming
// the file and "invalid JSON".
TEST(Faults, SummaryThatIsNotJson) {
  TempDir tmp("nf_faults");
  const std::string a = tmp.path + "/a", out = tmp.path + "/run";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, a));
  copy_run(a, out);
  const std::string text = read_file(out + "/summary.json");
  for (const std::string& broken : {text.substr(0, text.size() / 2), std::string()}) {
    SCOPED_TRACE(broken.empty() ? "empty" : "cut in half");
    write_file(out + "/summary.json", broken);
    const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
    EXPECT_EQ(rep.rc, 4) << rep.err;
    EXPECT_NE(rep.err.find(out + "/summary.json: invalid JSON"), std::string::npos) << rep.err;
    const CmdResult cmp = netfall(
        tmp.path, "compare " + sh_quote(a) + " " + sh_quote(out) + " --out " + sh_quote(tmp.path + "/cmp.html"));
    EXPECT_EQ(cmp.rc, 4) << cmp.err;
    EXPECT_NE(cmp.err.find(out + "/summary.json: invalid JSON"), std::string::npos) << cmp.err;
  }
}

// A complete run.h5 whose summary.json is gone: report refuses, naming summary.json;
// recover writes one from run.h5 (never claiming a completed run) and report then works.
TEST(Faults, MissingSummaryBesideACompleteRunFile) {
  TempDir tmp("nf_faults");
  const std::string out = tmp.path + "/run";
  ASSERT_NO_FATAL_FAILURE(finished_run(tmp.path, out));
  const std::string run_id = summary_of(out).value("run_id", "");
  fs::remove(out + "/summary.json");
  const CmdResult rep = netfall(tmp.path, "report " + sh_quote(out));
  EXPECT_EQ(rep.rc, 4) << rep.err;
  EXPECT_NE(rep.err.find(out + "/summary.json: summary not found"), std::string::npos) << rep.err;
  const CmdResult rec = netfall(tmp.path, "recover " + sh_quote(out));
  ASSERT_EQ(rec.rc, 0) << rec.err;
  const nlohmann::json s = summary_of(out);
  EXPECT_EQ(s.value("status", ""), "killed");  // the README's word for a summary recover writes
  EXPECT_EQ(s.value("message", "").find("was killed"), std::string::npos)
      << "a run.h5 closed by its run was not killed: " << s.value("message", "");
  EXPECT_NE(s.value("message", "").find("the run left no summary.json"), std::string::npos) << s.value("message", "");
  EXPECT_EQ(s.value("run_id", ""), run_id);
  const CmdResult again = netfall(tmp.path, "report " + sh_quote(out));
  EXPECT_EQ(again.rc, 0) << again.err;
  EXPECT_NE(read_file(out + "/dossier.html").find("The run did not complete."), std::string::npos);
}

}  // namespace
}  // namespace nf
