#include "mm/encoder/lattice_encoder.h"

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "mm/bitstream/stream.h"
#include "mm/encoder/face_encoder.h"
#include "record_fields.h"

namespace mm::enc {
namespace {

// Node positions along one side: 0, step, 2 step, ..., and the last.
std::vector<int> node_positions(int count, int step) {
  std::vector<int> p;
  for (int i = 0; i < count; i += step) p.push_back(i);
  if (p.back() != count - 1) p.push_back(count - 1);
  return p;
}

std::uint32_t weight(double w) {
  return std::uint32_t(std::lround(std::clamp(w, 0.0, 1.0) * bs::kTOne));
}

struct Triangle {
  int corner[3][2];  // (col, row) of sources 0, 1, 2
  std::vector<std::size_t> frames;
  std::vector<FaceTarget> targets;
};

}  // namespace

std::vector<std::uint8_t> encode_lattice(const FrameSource& source, const LatticeSettings& settings,
                                         LatticeStats& stats, const EncodeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  stats = LatticeStats{};
  if (!source.lattice) throw std::invalid_argument("lattice: the frames have no lattice positions");
  if (settings.step < 1) throw std::invalid_argument("lattice: the step must be at least 1");
  std::map<std::pair<int, int>, std::size_t> at;  // (col, row) -> frame
  int cols = 0, rows = 0;
  for (std::size_t f = 0; f < source.frame_count; ++f) {
    const auto [c, r] = source.lattice(f);
    if (c < 0 || r < 0)
      throw std::invalid_argument("lattice: frame " + std::to_string(f) + " has no lattice_index");
    if (!at.emplace(std::pair{c, r}, f).second)
      throw std::invalid_argument("lattice: frames " + std::to_string(at[{c, r}]) + " and " +
                                  std::to_string(f) + " share lattice position (" + std::to_string(c) + ", " +
                                  std::to_string(r) + ")");
    cols = std::max(cols, c + 1);
    rows = std::max(rows, r + 1);
  }
  if (std::size_t(cols) * std::size_t(rows) != source.frame_count)
    throw std::invalid_argument("lattice: " + std::to_string(source.frame_count) + " frames do not fill a " +
                                std::to_string(cols) + " x " + std::to_string(rows) + " lattice");
  const std::vector<int> nc = node_positions(cols, settings.step), nr = node_positions(rows, settings.step);
  stats.cols = cols;
  stats.rows = rows;
  stats.node_cols = int(nc.size());
  stats.node_rows = int(nr.size());
  if (nc.size() < 2 || nr.size() < 2)
    throw std::invalid_argument("lattice: needs at least 2 x 2 positions for triangles");

  // Node k is lattice node (k % node_cols, k / node_cols).
  std::map<std::pair<int, int>, std::uint32_t> node_of;
  for (std::size_t j = 0; j < nr.size(); ++j)
    for (std::size_t i = 0; i < nc.size(); ++i) node_of[{nc[i], nr[j]}] = std::uint32_t(j * nc.size() + i);

  // Two triangles per cell; each view goes to the first triangle holding it.
  std::vector<Triangle> triangles;
  std::vector<std::uint8_t> placed(source.frame_count, 0);
  for (const auto& [pos, node] : node_of) placed[at[pos]] = 1;
  for (std::size_t j = 0; j + 1 < nr.size(); ++j)
    for (std::size_t i = 0; i + 1 < nc.size(); ++i) {
      const int c0 = nc[i], c1 = nc[i + 1], r0 = nr[j], r1 = nr[j + 1];
      Triangle lower{{{c0, r0}, {c1, r0}, {c0, r1}}, {}, {}};
      Triangle upper{{{c1, r1}, {c0, r1}, {c1, r0}}, {}, {}};
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
          const std::size_t f = at[{c, r}];
          if (placed[f]) continue;
          const double u = double(c - c0) / (c1 - c0), v = double(r - r0) / (r1 - r0);
          FaceTarget t;
          t.camera = source.camera(f);
          Triangle& tri = u + v <= 1 ? lower : upper;
          if (u + v <= 1) {
            t.t = weight(u);
            t.t2 = weight(v);
          } else {
            t.t = weight(1 - u);
            t.t2 = weight(1 - v);
          }
          if (std::uint64_t(t.t) + t.t2 > bs::kTOne) t.t2 = bs::kTOne - t.t;
          tri.frames.push_back(f);
          tri.targets.push_back(t);
          placed[f] = 1;
        }
      triangles.push_back(std::move(lower));
      triangles.push_back(std::move(upper));
    }

  bs::StreamWriter writer(
      sequence_header(source, settings.fps_num, settings.fps_den, node_of.size(), triangles.size()));

  // Nodes first (all of them: every face needs three), then each triangle
  // and its frames. Node images stay loaded: a lattice's nodes are few.
  std::vector<RgbImage> colors(node_of.size());
  std::vector<DepthImage> depths(node_of.size());
  std::size_t done = 0;
  for (const auto& [pos, id] : node_of) {
    const std::size_t f = at[pos];
    source.load(f, colors[id], depths[id]);
    bs::Node node;
    node.node_id = id;
    node.frame_index = std::uint32_t(f);
    node.camera = node_camera(source.camera(f));
    node.lattice_col = pos.first;
    node.lattice_row = pos.second;
    const EncodedKeyframe coded = encode_keyframe(colors[id], settings.keyframe);
    node.keyframe_codec = coded.codec;
    node.payload = coded.payload;
    const std::size_t before = writer.size();
    writer.node(node);
    stats.bytes_keyframes += writer.size() - before;
    writer.frame(bs::node_frame(std::uint32_t(f), id));
    if (progress) progress(++done, source.frame_count);
  }
  for (std::size_t k = 0; k < triangles.size(); ++k) {
    const Triangle& tri = triangles[k];
    std::vector<SourceView> sources;
    std::uint32_t ids[3];
    for (int s = 0; s < 3; ++s) {
      ids[s] = node_of[{tri.corner[s][0], tri.corner[s][1]}];
      sources.push_back(
          {&colors[ids[s]], &depths[ids[s]], source.camera(at[{tri.corner[s][0], tri.corner[s][1]}])});
    }
    const FaceEncoding enc = encode_projective_face(sources, tri.targets, settings.arc);
    bs::Face face = enc.face;
    face.face_id = std::uint32_t(k);
    face.node_ids = {ids[0], ids[1], ids[2]};
    const std::size_t before = writer.size();
    writer.face(face, settings.zstd_level);
    stats.bytes_maps += writer.size() - before;
    stats.blocks += face.blocks.size();
    for (std::size_t i = 0; i < tri.frames.size(); ++i) {
      writer.frame(bs::face_frame(std::uint32_t(tri.frames[i]), face.face_id, tri.targets[i].t,
                                  enc.projective[i], tri.targets[i].t2));
      if (progress) progress(++done, source.frame_count);
    }
  }
  std::vector<std::uint8_t> bytes = writer.finish();
  stats.nodes = node_of.size();
  stats.faces = triangles.size();
  stats.bytes_total = bytes.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return bytes;
}

}  // namespace mm::enc
