// switchdyn view: writes the self-contained HTML skeleton viewer.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "datasets/asf_amc.h"
#include "datasets/bvh_writer.h"
#include "datasets/csv.h"
#include "datasets/preprocess.h"
#include "datasets/errors.h"
#include "plots/motion_inputs.h"
#include "plots/viewer_page.h"
#include "solvers/model/model_io.h"
#include "tools/arguments.h"
#include "tools/data_options.h"
#include "tools/viz_commands.h"

namespace switchdyn {

const char* const kViewUsage = R"(  switchdyn view  --data PATH [data options] --out FILE.html [--infer DIR[/NAME]] [--states FILE]
                  [--predicted FILE] [--generated FILE...] [--model M] [--sequence NAME] [--title T] [--play-fps F]
                  [--max-panels N]   a self-contained page playing the observed / predicted / generated motion
)";

const char* const kExportBvhUsage = R"(  switchdyn export-bvh --positions FILE.csv --skeleton FILE.bvh|FILE.asf --out FILE.bvh [--fps F]
                  [--sample N] [--first-frame N] [--no-input-twist] [--keep-proportions]
                  joint positions (infer's prediction.csv, generate output) as BVH rotations on the input skeleton
)";

namespace {

constexpr int kDefaultMaxPanels = 6;

std::set<std::string> merged(std::set<std::string> own, const std::set<std::string>& more) {
  own.insert(more.begin(), more.end());
  return own;
}

}  // namespace

int run_view(const std::vector<std::string>& args) {
  const Arguments a(args,
                    merged({"--out", "--infer", "--states", "--predicted", "--generated", "--model", "--sequence", "--title",
                            "--play-fps", "--max-panels"},
                           data_valued_options()),
                    data_flag_options());
  const std::string out = a.text("--out");
  if (std::filesystem::path(out).extension() != ".html") throw UsageError("--out: expected a file name ending in .html");
  std::unique_ptr<Model> model;
  if (a.has("--model")) model = std::make_unique<Model>(load_model(a.text("--model")));
  const LoadedData data = load_data(a, model ? model->frame_rate : 0.0);

  // The infer folder, when given, names the sequence and supplies states and prediction.
  std::string folder;
  if (a.has("--infer")) {
    const std::vector<std::string> folders = infer_folders(a.text("--infer"));
    folder = folders[0];
    if (a.has("--sequence")) folder = (std::filesystem::path(a.text("--infer")) / a.text("--sequence")).string();
    else if (folders.size() > 1) {
      for (const std::string& f : folders) {
        if (std::filesystem::path(f).filename() == data.originals[0].name) folder = f;
      }
    }
  }
  std::string name = a.text_or("--sequence", folder.empty() ? data.originals[0].name : std::filesystem::path(folder).filename().string());
  const Sequence* sequence = nullptr;
  for (const Sequence& s : data.originals) if (s.name == name) sequence = &s;
  if (!sequence) throw InputError("--data holds no sequence named '" + name + "'");

  ViewerScene scene = scene_skeleton_from(*sequence);
  if (a.has("--up-axis")) {
    const std::string up = a.text("--up-axis");
    scene.up_axis = up == "x" ? 0 : up == "z" ? 2 : 1;
  }
  scene.title = a.text_or("--title", sequence->name);
  scene.frame_rate = a.number_or("--play-fps", sequence->frame_rate > 0 ? sequence->frame_rate : 30.0, 0.1, 1000);
  const std::string what = sequence->source.empty() ? sequence->name : sequence->source;

  auto check_frames = [&](long frames, const std::string& file) {
    if (frames != sequence->num_frames()) {
      throw InputError(file + ": has " + std::to_string(frames) + " frames but " + what + " has " +
                       std::to_string(sequence->num_frames()) +
                       " after preprocessing: load the data as infer did (give --model, or infer's --fps and data options)");
    }
  };
  std::vector<int> states;
  const std::string states_path = a.has("--states") ? a.text("--states") : folder.empty() ? "" : folder + "/states.csv";
  if (!states_path.empty()) {
    const StatePath path = read_states_csv(states_path);
    check_frames(static_cast<long>(path.states.size()), states_path);
    states = path.states;
    scene.num_states = static_cast<int>(path.probabilities.cols());
  }
  ViewerMotion observed{"observed", "observed", viewer_points(*sequence, sequence->columns, sequence->values, what), states};
  scene.motions.push_back(observed);
  const std::string predicted_path = a.has("--predicted") ? a.text("--predicted") : folder.empty() ? "" : folder + "/prediction.csv";
  if (!predicted_path.empty()) {
    const Sequence predicted = read_csv_sequence(predicted_path);
    check_frames(predicted.num_frames(), predicted_path);
    scene.motions.push_back({"predicted (one step ahead)", "predicted",
                             viewer_points(*sequence, predicted.columns, predicted.values, predicted_path), states});
  }
  const size_t max_panels = static_cast<size_t>(a.integer_or("--max-panels", kDefaultMaxPanels, 1, 64));
  size_t skipped = 0;
  for (const std::string& file : a.list("--generated")) {
    const GeneratedMotion g = read_generated_csv(file);
    for (size_t k = 0; k < g.samples.size(); ++k) {
      if (scene.motions.size() >= max_panels) {
        ++skipped;
        continue;
      }
      const std::string label = "generated " + g.name + (g.samples.size() > 1 ? " #" + std::to_string(k) : "");
      scene.motions.push_back({label, "generated", viewer_points(*sequence, g.channels, g.samples[k], file),
                               g.states.empty() ? std::vector<int>{} : g.states[k]});
    }
  }
  if (skipped) std::fprintf(stderr, "view: %zu generated sample paths left out (--max-panels %zu)\n", skipped, max_panels);
  const std::filesystem::path parent = std::filesystem::path(out).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_file_atomically(out, viewer_html(scene));
  std::printf("wrote %s (%s: %d frames, %zu joints, %zu views)\n", out.c_str(), sequence->name.c_str(), sequence->num_frames(),
              scene.joints.size(), scene.motions.size());
  return 0;
}

int run_export_bvh(const std::vector<std::string>& args) {
  const Arguments a(args, {"--positions", "--skeleton", "--out", "--fps", "--sample", "--first-frame"},
                    {"--no-input-twist", "--keep-proportions"});
  const std::string skeleton = a.text("--skeleton"), out = a.text("--out");
  if (std::filesystem::path(out).extension() != ".bvh") throw UsageError("--out: expected a file name ending in .bvh");
  const GeneratedMotion motion = read_generated_csv(a.text("--positions"));
  const long sample = a.integer_or("--sample", 0, 0, static_cast<long>(motion.samples.size()) - 1);
  Sequence positions;
  positions.name = motion.name;
  positions.source = a.text("--positions");
  positions.columns = motion.channels;
  positions.values = motion.samples[sample];

  std::string ext = std::filesystem::path(skeleton).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  BvhFitOptions options;
  options.bone_lengths_from_positions = !a.has("--keep-proportions");
  BvhRig rig;
  double source_rate = kCmuFrameRate;
  if (ext == ".bvh") {
    BvhRigMotion input = read_bvh_rig(skeleton);
    rig = input.rig;
    source_rate = input.frame_rate > 0 ? input.frame_rate : source_rate;
    // Frame t of the positions is source frame first + t * step, as preprocessing resampled it.
    PreprocessOptions resample;
    if (a.has("--fps")) resample.fps = a.number_or("--fps", 0, 1e-3, 1e6);
    const ResamplePlan plan = plan_resampling(source_rate, resample);
    options.frame_rate = plan.rate;
    if (!a.has("--no-input-twist")) {
      for (const auto& local : input.local_rotations) options.twist_world_rotations.push_back(world_rotations(rig, local));
      options.twist_first = static_cast<double>(a.integer_or("--first-frame", 0, 0, 100000000));
      options.twist_step = plan.step;
    }
  } else if (ext == ".asf") {
    rig = rig_from_asf(read_asf(skeleton));
    PreprocessOptions resample;
    if (a.has("--fps")) resample.fps = a.number_or("--fps", 0, 1e-3, 1e6);
    options.frame_rate = plan_resampling(source_rate, resample).rate;
  } else {
    throw UsageError("--skeleton: expected a .bvh or .asf file, found '" + skeleton + "'");
  }
  const BvhExport result = fit_bvh_export(rig, positions, options);
  write_bvh(out, result);
  std::printf("wrote %s: %s\n", out.c_str(), result.BriefReport().c_str());
  return 0;
}

}  // namespace switchdyn
