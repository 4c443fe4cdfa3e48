#include "afford/tools/offline_affordances.hpp"

#include <optional>

#include "afford/affordance_hierarchy/embodiment.hpp"
#include "afford/affordance_hierarchy/extraction.hpp"
#include "afford/affordance_hierarchy/hierarchy.hpp"
#include "afford/common/error.hpp"
#include "afford/perception/pipeline.hpp"
#include "afford/scene_source/readers.hpp"
#include "afford/scene_source/source.hpp"

namespace afford::tools {

OfflineAffordances offline_affordances(const OfflineView& view, const std::vector<std::string>& labels,
                                       double threshold) {
  namespace ah = affordance_hierarchy;
  require_input(view.scene.empty() != view.cloud_file.empty(), "give exactly one of a scene or a cloud file");
  OfflineAffordances out;
  perception::PerceptionParams pp;
  if (!view.scene.empty()) {
    scene_source::SceneSourceParams sp;
    sp.scene = view.scene;
    scene_source::FrameSource source(sp);
    out.cloud = cloud::decode(source.frame(0).cloud);
    out.X_WC = source.X_WC();
    pp.up = {0, 0, 1};
  } else {
    out.cloud = cloud::decode(scene_source::read_cloud_file(view.cloud_file));
    pp.camera_pose = view.camera_pose;
  }
  perception::PerceptionPipeline pipeline(pp);
  if (view.scene.empty()) out.X_WC = pipeline.configured_camera_pose();
  perception::PerceptionFrame frame;
  pipeline.process(out.cloud, std::nullopt, out.X_WC, frame);
  require_input(frame.rejected.empty(), "perception rejected the cloud: " + frame.rejected);
  const ah::Hierarchy hierarchy = ah::Hierarchy::paper();
  ah::ExtractionParams xp;
  xp.threshold = threshold;
  const ah::Extractor extractor(hierarchy, ah::load_embodiment(view.embodiment), xp);
  ah::Extraction extraction;
  extractor.extract(frame.primitives, extraction, labels);
  out.affordances.reserve(extraction.affordances.size());
  for (const auto& a : extraction.affordances) {
    out.affordances.push_back({extraction.label(a), extraction.e1(a),
                               a.bimanual() ? std::optional(extraction.e2(a)) : std::nullopt, a.certainty});
  }
  out.primitives = std::move(frame.primitives);
  return out;
}

}  // namespace afford::tools
