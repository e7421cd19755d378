// What the viewer works on, without the window: the compiled asset, the play
// and parameterize models built on it, and, when it opened a project or
// motion files, the author model. An author edit makes the asset stale; the
// graph is then compiled again on a background thread while play goes on
// with the old one, and the models switch to the new asset when it is ready
// (poll()). The window (main.cpp) draws it; tests drive it.
#pragma once

#include <cstdint>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "author_model.h"
#include "fatgraph/core/error.h"
#include "fatgraph/offline/build_profile.h"
#include "fatgraph/runtime/asset.h"
#include "param_model.h"
#include "play_model.h"

namespace fg::viewer {

struct SessionInputs {
  // One compiled asset (.fg), one project (.fgproj), or motion files and
  // folders of them (.bvh, .amc, .fbx, .gltf, .glb, .dae), built as `fatgraph build` builds them.
  std::vector<std::string> files;
  // For motion files: the settings of the build (build_profile.h), and the
  // project file author mode saves to (empty: edits stay in memory).
  BuildProfile profile = BuildProfile::kGeneral;
  std::string project_output;
};

class ViewerSession {
 public:
  // Opens the inputs and compiles the first asset. Errors: an empty list,
  // an asset or project beside other files, a file that cannot be read,
  // built or compiled (its own error).
  [[nodiscard]] static Result<std::unique_ptr<ViewerSession>> open(const SessionInputs& inputs);
  ~ViewerSession();
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;

  // The asset playing now and its models. A swap (poll() returning true)
  // replaces all three: references taken before it dangle.
  const rt::Asset& asset() const { return *asset_; }
  PlayModel& play() { return *play_; }
  ParamModel& param() { return *param_; }
  // Null for a compiled asset (there is no graph to edit).
  AuthorModel* author() { return author_ ? &*author_ : nullptr; }
  const AuthorModel* author() const { return author_ ? &*author_ : nullptr; }
  // The motion files a build read (empty for an asset or a project).
  const std::vector<std::string>& built_from() const { return built_from_; }

  // Starts compiling the author model's graph on a background thread when
  // it was edited since the asset playing was compiled; nothing while a
  // compile runs (the next call after it ends starts another if the
  // project changed again) or without an author model. Cheap to call every
  // frame.
  void recompile_if_edited();
  // Installs a finished compile: a new asset, play model (the character
  // goes on from where it stood, facing the same way, with the same crowd
  // size) and parameterize model. True when it swapped; a failed compile
  // keeps the old asset and says why in status().
  bool poll();
  // Blocks until a running compile ends, then polls (scripted runs, tests).
  bool wait();
  bool compiling() const { return pending_.valid(); }
  // The project revision (AuthorModel::revision) the asset playing was
  // compiled from, and how many swaps there were.
  std::uint64_t compiled_revision() const { return compiled_revision_; }
  int swaps() const { return swaps_; }
  // One line for the panel: what is playing, a compile under way, or the
  // last compile's error.
  const std::string& status() const { return status_; }

 private:
  ViewerSession() = default;
  void install(rt::Asset asset);

  // Declared before the future so that destruction waits for the compile
  // (the future's destructor) while the author model it reads still exists.
  std::optional<AuthorModel> author_;
  std::unique_ptr<rt::Asset> asset_;
  std::unique_ptr<PlayModel> play_;
  std::unique_ptr<ParamModel> param_;
  std::vector<std::string> built_from_;
  std::uint64_t compiled_revision_ = 0;
  std::uint64_t pending_revision_ = 0;
  std::future<Result<rt::Asset>> pending_;
  int swaps_ = 0;
  std::string status_;
};

}  // namespace fg::viewer
