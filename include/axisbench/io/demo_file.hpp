#pragma once
// Demonstration datasets in HDF5, in the LIBERO/robomimic layout (DESIGN.md, "Demonstrations"),
// so that h5py, robomimic and LIBERO loaders read them without conversion:
//
//   data/                      attrs: env_args (UTF-8 JSON string), total (int64, all samples)
//     demo_<k>/                attrs: num_samples (int64), seed (uint64), success (bool)
//       actions                (T, 7) float32
//       states                 (T, S) float64
//       rewards, dones         (T,) uint8
//       obs/<image>            (T, H, W, 3) uint8, RGB, row 0 at the top; one frame per chunk,
//                              gzip-compressed
//       obs/<array>            (T, ...) float64
//       obs/<float32 array>    (T, ...) float32, one frame per chunk, shuffled and gzipped
//                              (e.g. per-pixel camera rays, (T, H, W, 6))
//     demo_<k> may carry further float64 attributes (DemoRecord::attributes, e.g.
//     azimuth_offset_deg) and data further UTF-8 string attributes (SetDataAttribute, e.g.
//     cues: the JSON list of the recorded cues' configurations).
//
// k counts from 0 in the order demos are added. `success` is stored as h5py stores a numpy
// bool (an int8 enum FALSE = 0, TRUE = 1). num_samples is written last, so a demo group
// without it is one whose writing was interrupted.
//
// Crash safety: DemoWriter writes to `<path>.partial` and renames it to `path` only in Close(),
// so a file under the final name is always complete. Each AddDemo ends with a flush, so after
// a crash the .partial file holds every demo whose AddDemo returned; it normally opens with h5py
// and DemoReader as it is (the default HDF5 file format has no "open for writing" flag to
// clear), the interrupted demo being absent or lacking num_samples. HDF5 1.10 does not promise
// that a file killed in the middle of a write is readable, so the safe recovery is: open the
// .partial, copy the complete demos out (or rerun the remaining episodes), never append to it.
//
// The HDF5 library is an implementation detail (linked privately); its own error printing is
// silenced and its failures surface as axisbench::Error. Debian's HDF5 is not thread-safe:
// make every DemoWriter / DemoReader call of a process from one thread at a time (a demo
// command with several workers hands finished demos to one writer). While a writer holds the
// .partial file, HDF5's file lock keeps other processes from opening it unless they set
// HDF5_USE_FILE_LOCKING=FALSE; the lock dies with the writer's process.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace axisbench::io {

// T RGB frames, (T, H, W, 3) uint8, row-major, row 0 at the top of the image.
struct ImageSequence {
  int height = 0;
  int width = 0;
  std::vector<uint8_t> rgb;  // T * height * width * 3 values
  int frames() const;        // T; 0 if height or width is 0
};

// T arrays of one shape, (T, frame_shape...) float64, row-major.
struct ArraySequence {
  std::vector<int> frame_shape;  // e.g. {3} for ee_pos, {3, 3} for intrinsics; {} for scalars
  std::vector<double> values;    // T * prod(frame_shape) values
  int frames() const;
};

// T float32 arrays of one shape, (T, frame_shape...) float32, row-major.
struct Float32Sequence {
  std::vector<int> frame_shape;  // e.g. {H, W, 6}
  std::vector<float> values;     // T * prod(frame_shape) values
  int frames() const;
};

// One demonstration: T control steps.
struct DemoRecord {
  std::vector<float> actions;    // (T, 7): [dx, dy, dz, droll, dpitch, dyaw, gripper] per step
  int state_size = 0;            // S
  std::vector<double> states;    // (T, S): World::GetState() before each action
  std::vector<uint8_t> rewards;  // (T,): LIBERO's sparse reward, 1 at the success step
  std::vector<uint8_t> dones;    // (T,): 1 at the last step
  std::map<std::string, ImageSequence> images;  // obs/<name>, e.g. "agentview_rgb"
  std::map<std::string, ArraySequence> arrays;  // obs/<name>, e.g. "ee_pos", "joint_states"
  std::map<std::string, Float32Sequence> float32_arrays;  // obs/<name>, e.g. "agentview_plucker"
  std::map<std::string, double> attributes;  // further float64 attributes of demo_<k>
  uint64_t seed = 0;                            // the episode's seed
  bool success = false;

  int num_samples() const { return static_cast<int>(actions.size() / 7); }  // T
};

class DemoWriter {
 public:
  struct Options {
    int gzip_level = 4;  // 0..9, for the image datasets
  };

  // Creates `<path>.partial` (replacing any such file) with data/env_args = env_args_json and
  // data/total = 0. Throws Error naming the file if it cannot be created.
  DemoWriter(std::filesystem::path path, const std::string& env_args_json);
  DemoWriter(std::filesystem::path path, const std::string& env_args_json, Options options);
  // Without Close(), closes the .partial file (everything added stays readable in it) and
  // leaves it there: the final name is never written.
  ~DemoWriter();
  DemoWriter(const DemoWriter&) = delete;
  DemoWriter& operator=(const DemoWriter&) = delete;
  DemoWriter(DemoWriter&&) noexcept;
  DemoWriter& operator=(DemoWriter&&) noexcept;

  // Writes demo_<k> (k = num_demos() before the call, returned), updates data/total and
  // flushes the file. Throws InputError naming the dataset if a shape does not match T
  // (T = actions.size() / 7 must be at least 1) or a name is empty or holds '/' (nothing is
  // written then); Error if HDF5 fails to write (disk full, say), after which the writer
  // should be abandoned: the .partial keeps the demos before this one.
  int AddDemo(const DemoRecord& demo);

  // Sets the UTF-8 string attribute `name` of data (not env_args or total), e.g. "cues".
  // Throws InputError for a reserved or empty name.
  void SetDataAttribute(const std::string& name, const std::string& value);

  // Closes the file and renames it to path() (replacing a file there). Further calls throw.
  void Close();

  int num_demos() const;
  int64_t total_samples() const;
  const std::filesystem::path& path() const;
  std::filesystem::path partial_path() const;  // path() + ".partial"

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads a demonstration file (any file in the layout above, e.g. one written with h5py).
class DemoReader {
 public:
  struct DemoInfo {
    std::string name;  // "demo_<k>"
    int num_samples = 0;
    uint64_t seed = 0;
    bool success = false;
  };

  // Opens the file and lists its demos. Throws InputError naming the file for a missing or
  // unreadable file, a missing data group or env_args attribute.
  explicit DemoReader(const std::filesystem::path& path);
  ~DemoReader();
  DemoReader(DemoReader&&) noexcept;
  DemoReader& operator=(DemoReader&&) noexcept;

  const std::filesystem::path& path() const;
  const std::string& env_args() const;  // data/env_args
  // A string attribute of data, or nullopt if absent (throws InputError if not a string).
  std::optional<std::string> DataAttribute(const std::string& name) const;
  int64_t total() const;                // data/total
  int num_demos() const;                // demo_<k> groups, k = 0 .. num_demos() - 1

  // Attributes of demo_<k>. Throws InputError naming the group if k is out of range or the
  // demo is incomplete (no num_samples: its writing was interrupted).
  DemoInfo Info(int k) const;

  // actions, states, rewards, dones and attributes of demo_<k> (float attributes other than
  // those of DemoInfo into `attributes`); with `with_obs` also every obs/ dataset (uint8
  // (T, H, W, 3) ones into images, float32 ones into float32_arrays, the others into arrays as
  // float64).
  // Throws InputError naming the dataset for a missing key or a shape that disagrees with
  // num_samples.
  DemoRecord Read(int k, bool with_obs = false) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace axisbench::io
