// `nbv human`: the paper's human comparison (docs/HUMAN.md). A person chooses each next view on a
// local page; the engine plans, moves and senses exactly as `nbv explore` does. The person is a
// ranking (Explorer::setRankingHook) of the candidates the engine sampled and evaluated, so the
// run is SimulatedRun::run, the one orchestration, and its directory has the same format.
#include <spdlog/spdlog.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "nbv/core/error.hpp"
#include "nbv/exploration/explorer.hpp"
#include "nbv/report/report.hpp"
#include "nbv/sensor_sim/depth_renderer.hpp"
#include "nbv/simulation/oracle_cache.hpp"
#include "nbv/simulation/simulated_run.hpp"
// Last: it includes <resolv.h>, whose `_res` macro breaks Eigen's headers included after it.
#include <httplib.h>

namespace nbv::cli {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct HumanOptions {
  std::string scene = scene::kDefaultScene;
  std::string config;
  std::optional<std::uint64_t> seed;
  std::string out;
  int port = 8480;
  std::string condition = "blind";
  double idle_timeout_s = 10;
  bool no_oracle = false;
  std::string cache_dir;
  bool force = false;
};

/// What the page and the loop share. The loop thread publishes an iteration's candidates and
/// waits; the server's threads read them and deliver the person's choice or Stop.
class Session {
 public:
  Session(std::string condition, double idle_timeout_s) : condition_(std::move(condition)), idle_s_(idle_timeout_s) {}

  /// Any request of the page: the sign that the tab is open.
  void seen() {
    std::lock_guard<std::mutex> lock(m_);
    last_seen_ = Clock::now();
  }

  /// The page asks for the state; `shown` is the iteration whose candidates it has on screen
  /// (-1: none yet). Think time runs from the page first showing the waiting candidates.
  json state(int shown) {
    std::lock_guard<std::mutex> lock(m_);
    last_seen_ = Clock::now();
    if (pending_ && !shown_ && shown == (*pending_)["iteration"].get<int>()) {
      shown_ = true;
      shown_at_ = Clock::now();
    }
    json j = {{"phase", phase_}, {"condition", condition_}, {"report_version", report_version_}};
    if (pending_) j["proposal"] = *pending_;
    return j;
  }

  /// What the person decided (await()).
  struct Decision {
    enum Kind { Pick, Place, Stop, TabClosed } kind = Pick;
    int candidate = -1;               ///< Pick
    exploration::PlacedView placed;   ///< Place (its iteration is the loop's to set)
    double think_s = 0;
  };

  /// The person's choice: a candidate index of the shown proposal, a placed view (already
  /// checked), or Stop. The error when refused.
  std::string choose(std::optional<int> candidate, std::optional<exploration::PlacedView> placed, bool stop) {
    std::lock_guard<std::mutex> lock(m_);
    if (!pending_) return "no iteration is waiting for a choice";
    if (!stop && !placed) {
      const int n = static_cast<int>((*pending_)["candidates"].size());
      if (!candidate || *candidate < 0 || *candidate >= n)
        return "candidate must be an index of this iteration's candidates, 0.." + std::to_string(n - 1);
    }
    Decision d;
    d.kind = stop ? Decision::Stop : placed ? Decision::Place : Decision::Pick;
    if (placed) d.placed = *placed;
    if (d.kind == Decision::Pick) d.candidate = *candidate;
    choice_ = d;
    cv_.notify_all();
    return "";
  }

  /// Server thread: the engine's check of a placed view (ChoiceContext::check), run on the loop's
  /// thread while it waits for the choice, so that the map is never read while the loop changes
  /// it. The refusal's reason, or "" when the view is accepted.
  std::string check(const exploration::PlacedView& v) {
    std::unique_lock<std::mutex> lock(m_);
    const auto waiting = [&] { return pending_.has_value() && !choice_; };
    cv_.wait_for(lock, std::chrono::seconds(30), [&] { return !check_request_ || !waiting(); });
    if (!waiting() || check_request_) return "no iteration is waiting for a choice";
    const std::uint64_t id = ++check_seq_;
    check_request_ = v;
    cv_.notify_all();
    cv_.wait_for(lock, std::chrono::seconds(30), [&] { return check_done_ >= id || !waiting(); });
    if (check_done_ < id) return "no iteration is waiting for a choice";
    return check_reason_;
  }

  /// Loop thread: shows `proposal`, answers the page's checks with `check`, and waits for the
  /// person's decision (TabClosed when the page stopped polling).
  Decision await(json proposal, const std::function<exploration::PlacementCheck(const Isometry3&)>& check) {
    std::unique_lock<std::mutex> lock(m_);
    pending_ = std::move(proposal);
    shown_ = false;
    choice_.reset();
    phase_ = "choose";
    for (;;) {
      if (cv_.wait_for(lock, std::chrono::milliseconds(200), [&] { return choice_.has_value() || check_request_; })) {
        if (choice_) break;
        const exploration::PlacedView v = *check_request_;
        const std::uint64_t id = check_seq_;
        lock.unlock();
        std::string reason;
        try {
          reason = check(exploration::poseOf(v, "the placed view")).reason;
        } catch (const InputError& e) {
          reason = e.what();
        }
        lock.lock();
        check_reason_ = reason;
        check_done_ = id;
        check_request_.reset();
        cv_.notify_all();
        continue;
      }
      // A page that connected and then stopped polling is a closed tab: the run is interrupted.
      if (last_seen_ && Clock::now() - *last_seen_ > std::chrono::duration<double>(idle_s_)) {
        choice_ = Decision{};
        choice_->kind = Decision::TabClosed;
        break;
      }
    }
    Decision d = *choice_;
    d.think_s = shown_ ? std::chrono::duration<double>(Clock::now() - shown_at_).count() : 0.0;
    pending_.reset();
    check_request_.reset();
    phase_ = "moving";
    cv_.notify_all();
    return d;
  }

  void setPhase(const std::string& p) {
    std::lock_guard<std::mutex> lock(m_);
    phase_ = p;
  }
  int reportVersion() {
    std::lock_guard<std::mutex> lock(m_);
    return report_version_;
  }
  void reportWritten() {
    std::lock_guard<std::mutex> lock(m_);
    ++report_version_;
  }
  void setDepthPng(std::string bytes) {
    std::lock_guard<std::mutex> lock(m_);
    depth_png_ = std::move(bytes);
  }
  std::string depthPng() {
    std::lock_guard<std::mutex> lock(m_);
    return depth_png_;
  }
  const std::string& condition() const { return condition_; }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::string condition_;
  double idle_s_;
  std::string phase_ = "starting";
  std::optional<json> pending_;
  bool shown_ = false;
  Clock::time_point shown_at_;
  std::optional<Clock::time_point> last_seen_;
  std::optional<Decision> choice_;
  std::optional<exploration::PlacedView> check_request_;
  std::uint64_t check_seq_ = 0, check_done_ = 0;
  std::string check_reason_;
  int report_version_ = 0;
  std::string depth_png_;
};

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json poseJson(const Isometry3& T) {
  const Quat q(T.rotation());
  const Vec3 t = T.translation();
  return {{"position", {t.x(), t.y(), t.z()}}, {"quaternion", {q.w(), q.x(), q.y(), q.z()}}};
}

/// A placed view as the page sends it: {position: [x, y, z], quaternion: [w, x, y, z]}.
exploration::PlacedView placedViewOf(const json& j) {
  exploration::PlacedView v;
  if (!j.is_object() || !j.contains("position") || !j.contains("quaternion") || !j["position"].is_array() ||
      j["position"].size() != 3 || !j["quaternion"].is_array() || j["quaternion"].size() != 4)
    throw InputError("the placed view", "", "must be {position: [x, y, z], quaternion: [w, x, y, z]}");
  for (int i = 0; i < 3; ++i) v.position[i] = j["position"][i].get<double>();
  for (int i = 0; i < 4; ++i) v.quaternion[i] = j["quaternion"][i].get<double>();
  return v;
}

/// The candidates as the page shows them (pose always, the engine's figures only when assisted)
/// and the camera where it stands, where the gizmo of place mode starts.
json proposalJson(int iteration, const std::vector<exploration::CandidateRecord>& cands, bool assisted,
                  const Isometry3& camera) {
  json list = json::array();
  for (const auto& c : cands) {
    const Quat q(c.candidate.T_W_C.rotation());
    const Vec3 t = c.candidate.T_W_C.translation();
    json j = {{"position", {t.x(), t.y(), t.z()}}, {"quaternion", {q.w(), q.x(), q.y(), q.z()}}, {"cluster", c.candidate.cluster}};
    if (assisted) {
      j["score"] = c.score;
      j["utility"] = c.utility;
      j["n_first"] = c.n_first;
      j["n_posterior"] = c.n_posterior;
    }
    list.push_back(std::move(j));
  }
  return {{"iteration", iteration}, {"candidates", std::move(list)}, {"camera", poseJson(camera)}};
}

int runHuman(const HumanOptions& o) {
  if (o.condition != "blind" && o.condition != "assisted")
    throw InputError("--condition", "", "must be blind or assisted, got '" + o.condition + "'");
  const std::string out_dir = o.out.empty() ? "runs/human" : o.out;
  simulation::SimulatedRunOptions opts;
  opts.config = o.config.empty() ? simulation::parseRunConfig("", "defaults") : simulation::loadRunConfig(o.config);
  opts.config_file = o.config;
  if (o.seed) opts.config.exploration.seed = *o.seed;
  opts.scene = o.scene;
  opts.out_dir = out_dir;
  opts.force = o.force;
  opts.oracle = !o.no_oracle;
  opts.oracle_options.cache_dir = o.cache_dir.empty() ? simulation::defaultCacheDir() : o.cache_dir;
  simulation::SimulatedRun run(opts);

  Session session(o.condition, o.idle_timeout_s);
  exploration::ChooserRecord chooser;
  chooser.explorer = "human";
  chooser.condition = o.condition;
  run.writer().setChooser(chooser);
  const fs::path depth_file = fs::temp_directory_path() / ("nbv-human-depth-" + std::to_string(::getpid()) + ".png");

  // The page: the run's own report (the report's 3D view, layers and plots), rewritten before
  // every choice, which shows the waiting candidates when served by this command.
  auto refreshPage = [&] {
    report::writeReport(out_dir);
    const sensor_sim::Frame frame = [&] {
      Rng rng(0);  // the page's image only: the run's camera keeps its own noise streams
      return run.world().renderer().render(run.world().robot().cameraPose(run.arm().joints()), rng);
    }();
    sensor_sim::writeDepthPng(depth_file.string(), frame.depth);
    session.setDepthPng(readFile(depth_file));
    session.reportWritten();
  };

  std::atomic<bool> tab_closed{false};
  run.explorer().setChoiceHook([&](const exploration::ChoiceContext& ctx) {
    exploration::Choice choice;
    const std::vector<exploration::CandidateRecord>& cands = ctx.candidates;
    if (cands.empty()) return choice;
    refreshPage();
    const Isometry3 camera = run.world().robot().cameraPose(run.arm().joints());
    Session::Decision d =
        session.await(proposalJson(ctx.iteration, cands, o.condition == "assisted", camera), ctx.check);
    if (d.kind == Session::Decision::Stop) throw exploration::StopExploring{};
    if (d.kind == Session::Decision::TabClosed) {
      tab_closed = true;
      run.requestStop();  // the loop stops before planning: the run stays resumable
      return choice;
    }
    if (d.kind == Session::Decision::Place) {
      d.placed.iteration = ctx.iteration;
      choice.placed = exploration::poseOf(d.placed, "the placed view");
      chooser.placed_views.push_back(d.placed);
      chooser.choices.push_back(exploration::ChooserRecord::kPlace);
    } else {
      // The chosen view first; the others keep the engine's order, so a failed plan falls back as
      // the loop would. The engine's own best keeps every utility as it was (the same records).
      std::vector<double>& u = choice.utilities;
      for (const exploration::CandidateRecord& c : cands) u.push_back(c.utility);
      const double top = *std::max_element(u.begin(), u.end());
      if (u[d.candidate] < top) u[d.candidate] = top + std::max(1.0, std::abs(top));
      chooser.choices.push_back(exploration::ChooserRecord::kPick);
    }
    chooser.think_time_s.push_back(d.think_s);
    chooser.think_time_total_s += d.think_s;
    run.writer().setChooser(chooser);
    return choice;
  });

  httplib::Server server;
  const std::string page_file = (fs::path(out_dir) / "report.html").string();
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    session.seen();
    res.set_header("Cache-Control", "no-store");
    // Before the first report (the first frame, sampling and evaluation) the page waits for it.
    if (session.reportVersion() == 0)
      res.set_content("<!doctype html><meta http-equiv=\"refresh\" content=\"1\"><title>nbv human</title>"
                      "<p>Preparing the first candidates&hellip;</p>",
                      "text/html; charset=utf-8");
    else
      res.set_content(readFile(page_file), "text/html; charset=utf-8");
  });
  server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  server.Get("/api/state", [&](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    int shown = -1;
    if (req.has_param("shown")) shown = std::atoi(req.get_param_value("shown").c_str());
    res.set_content(session.state(shown).dump(), "application/json");
  });
  server.Get("/api/depth.png", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(session.depthPng(), "image/png");
  });
  server.Post("/api/choose", [&](const httplib::Request& req, httplib::Response& res) {
    std::string error;
    try {
      const json j = json::parse(req.body);
      const bool stop = j.value("stop", false);
      std::optional<int> c;
      if (j.contains("candidate") && j["candidate"].is_number_integer()) c = j["candidate"].get<int>();
      std::optional<exploration::PlacedView> placed;
      if (!stop && j.contains("place")) {
        placed = placedViewOf(j["place"]);
        error = session.check(*placed);  // refused as the live check refuses it
      }
      if (error.empty()) error = session.choose(c, placed, stop);
    } catch (const json::exception& e) {
      error = std::string("the request is not JSON: ") + e.what();
    } catch (const InputError& e) {
      error = e.what();
    }
    res.status = error.empty() ? 200 : 400;
    res.set_content(json{{"ok", error.empty()}, {"error", error.empty() ? json(nullptr) : json(error)}}.dump(),
                    "application/json");
  });
  // Place mode's live check, called while the person drags the gizmo (debounced by the page).
  server.Post("/api/check", [&](const httplib::Request& req, httplib::Response& res) {
    session.seen();
    std::string error;
    try {
      error = session.check(placedViewOf(json::parse(req.body)));
    } catch (const json::exception& e) {
      error = std::string("the request is not JSON: ") + e.what();
    } catch (const InputError& e) {
      error = e.what();
    }
    res.set_content(json{{"ok", error.empty()}, {"reason", error.empty() ? json(nullptr) : json(error)}}.dump(),
                    "application/json");
  });
  if (!server.bind_to_port("127.0.0.1", o.port)) throw InputError("--port", std::to_string(o.port), "cannot listen on 127.0.0.1 there");
  std::thread http([&] { server.listen_after_bind(); });
  std::printf("nbv human (%s): open http://127.0.0.1:%d/\n", o.condition.c_str(), o.port);
  std::fflush(stdout);

  exploration::RunSummary summary;
  try {
    summary = run.run();
  } catch (...) {
    server.stop();
    http.join();
    throw;
  }
  run.writer().setChooser(chooser);
  session.setPhase("finished");
  report::writeReport(out_dir);
  session.reportWritten();
  std::printf("finished: %s after %d views, think time %.1f s of %.1f s\n", exploration::toString(summary.stop_reason),
              summary.views, chooser.think_time_total_s, summary.total_time_s);
  if (tab_closed) std::printf("the page closed: resume autonomously with nbv explore --resume %s\n", out_dir.c_str());
  std::fflush(stdout);
  // A page that is still open sees "finished" before the server goes.
  std::this_thread::sleep_for(std::chrono::milliseconds(tab_closed ? 0 : 1500));
  server.stop();
  http.join();
  std::error_code ec;
  fs::remove(depth_file, ec);
  if (summary.stop_reason == exploration::StopReason::Interrupted) return kRunFailed;
  return exploration::isFailure(summary.stop_reason) || run.collisions() > 0 ? kRunFailed : kOk;
}

}  // namespace

void registerHuman(CLI::App& app) {
  auto o = std::make_shared<HumanOptions>();
  auto* cmd = app.add_subcommand("human", "a person chooses the views on a local page; the engine plans, moves and "
                                          "senses (docs/HUMAN.md)");
  cmd->add_option("--scene", o->scene, "built-in scene name or scene YAML file")->capture_default_str();
  cmd->add_option("--config", o->config, "run configuration YAML (see configs/default.yaml)");
  cmd->add_option("--seed", o->seed, "random seed (overrides the config's seed)");
  cmd->add_option("--out", o->out, "run directory (default runs/human), as nbv explore's --out");
  cmd->add_flag("--force", o->force, "delete the run directory already in --out first");
  cmd->add_option("--port", o->port, "port on 127.0.0.1 for the page")->capture_default_str();
  cmd->add_option("--condition", o->condition, "blind (candidates without scores) or assisted (with them)")
      ->capture_default_str();
  cmd->add_option("--idle-timeout", o->idle_timeout_s,
                  "seconds without the page polling, while a choice is awaited, after which the tab counts as "
                  "closed and the run is interrupted (resumable)")
      ->capture_default_str();
  cmd->add_flag("--no-oracle", o->no_oracle, "skip the coverage oracle (no observable_known_fraction)");
  cmd->add_option("--cache-dir", o->cache_dir, "where cached coverage oracles live (as nbv explore's)");
  cmd->callback([o] {
    int rc = kOk;
    try {
      rc = runHuman(*o);
    } catch (const InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      rc = kBadInput;
    }
    if (rc != kOk) throw CLI::RuntimeError(rc);
  });
}

}  // namespace nbv::cli
