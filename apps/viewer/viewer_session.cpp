#include "viewer_session.h"

#include <chrono>
#include <utility>

#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/build.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/runtime/asset_file.h"

namespace fg::viewer {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string graph_line(const rt::Asset& a) {
  return std::to_string(a.hubs().size()) + " hub(s), " + std::to_string(a.fat_edges().size()) +
         " fat edge(s)";
}

}  // namespace

ViewerSession::~ViewerSession() = default;

Result<std::unique_ptr<ViewerSession>> ViewerSession::open(const SessionInputs& inputs) {
  if (inputs.files.empty())
    return Error{"", 0,
                 "no input: give a compiled asset (.fg), a project (.fgproj) or motion files",
                 ErrorCode::kInvalidArgument, "files"};
  std::unique_ptr<ViewerSession> s(new ViewerSession());
  const std::string& first = inputs.files[0];
  const bool asset_file = ends_with(first, ".fg"), project_file = ends_with(first, ".fgproj");
  if ((asset_file || project_file) && inputs.files.size() > 1)
    return Error{first, 0,
                 std::string("a ") + (asset_file ? "compiled asset" : "project") +
                     " is opened alone, not beside other files",
                 ErrorCode::kInvalidArgument, "files"};
  if (asset_file) {
    auto asset = rt::load_asset(first);
    if (!asset) return asset.error();
    s->install(std::move(*asset));
    s->status_ = "playing " + first + ": " + graph_line(s->asset());
    return s;
  }
  if (project_file) {
    auto opened = AuthorModel::open(first);
    if (!opened) return opened.error();
    s->author_.emplace(std::move(*opened));
  } else {
    BuildRequest request;
    auto files = motion_files_of(inputs.files);
    if (!files) return files.error();
    request.files = std::move(*files);
    request.import.fps = 30.0;  // `fatgraph build`'s working rate
    request.profile = inputs.profile;
    auto built = build_project(request);
    if (!built) return built.error();
    s->built_from_ = request.files;
    s->author_.emplace(AuthorModel::from_build(std::move(*built), inputs.project_output));
  }
  // The author model's own clips and features: imported once, for both.
  const AuthorModel& author = *s->author_;
  auto asset = compile_project(author.project(), author.clips(), author.features());
  if (!asset) {
    Error e = asset.error();
    if (e.file.empty()) e.file = first;
    return e;
  }
  s->compiled_revision_ = author.revision();
  s->install(std::move(*asset));
  s->status_ = "playing the graph of " + first + ": " + graph_line(s->asset());
  return s;
}

void ViewerSession::install(rt::Asset asset) {
  Vec3 position{};
  float heading = 0.0f;
  int crowd = 0;
  if (play_) {
    position = play_->character().root().translation;
    position.y = 0.0f;
    heading = play_->character().heading();
    crowd = play_->crowd_size();
  }
  // New models first, then the old ones go, then their asset.
  auto next = std::make_unique<rt::Asset>(std::move(asset));
  auto play = std::make_unique<PlayModel>(*next, position, heading);
  if (crowd > 0) play->set_crowd(crowd);
  auto param = std::make_unique<ParamModel>(*next);
  play_ = std::move(play);
  param_ = std::move(param);
  asset_ = std::move(next);
}

void ViewerSession::recompile_if_edited() {
  if (!author_ || pending_.valid() || author_->revision() == compiled_revision_) return;
  pending_revision_ = author_->revision();
  status_ = "compiling the edited graph...";
  // The project is copied (edits go on meanwhile); clips and features never
  // change after opening, and the future's wait in ~ViewerSession keeps
  // them alive for as long as the compile reads them.
  const AuthorModel* author = &*author_;
  pending_ = std::async(std::launch::async, [project = author->project(), author] {
    return compile_project(project, author->clips(), author->features());
  });
}

bool ViewerSession::poll() {
  if (!pending_.valid() || pending_.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
    return false;
  Result<rt::Asset> done = pending_.get();
  // The revision is taken as compiled either way: a graph that does not
  // compile is not retried until it is edited again.
  compiled_revision_ = pending_revision_;
  if (!done) {
    status_ = "the edited graph does not compile (still playing the previous one): " +
              done.error().message;
    return false;
  }
  install(std::move(*done));
  ++swaps_;
  status_ = "playing the edited graph: " + graph_line(*asset_);
  return true;
}

bool ViewerSession::wait() {
  if (pending_.valid()) pending_.wait();
  return poll();
}

}  // namespace fg::viewer
