#include "mm/encoder/lattice_encoder.h"

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

#include "frame_param_coder.h"
#include "mm/bitstream/stream.h"
#include "mm/encoder/face_encoder.h"
#include "node_geometry_encoder.h"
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

using Position = std::pair<int, int>;  // (col, row)

// The frames' lattice positions, checked to fill a cols x rows lattice.
struct LatticeLayout {
  std::map<Position, std::size_t> at;  // (col, row) -> frame
  int cols = 0, rows = 0;
};

LatticeLayout lattice_layout(const FrameSource& source) {
  LatticeLayout layout;
  auto& at = layout.at;
  for (std::size_t f = 0; f < source.frame_count; ++f) {
    const auto [c, r] = source.lattice(f);
    if (c < 0 || r < 0)
      throw std::invalid_argument("lattice: frame " + std::to_string(f) + " has no lattice_index");
    if (!at.emplace(Position{c, r}, f).second)
      throw std::invalid_argument("lattice: frames " + std::to_string(at[{c, r}]) + " and " +
                                  std::to_string(f) + " share lattice position (" + std::to_string(c) + ", " +
                                  std::to_string(r) + ")");
    layout.cols = std::max(layout.cols, c + 1);
    layout.rows = std::max(layout.rows, r + 1);
  }
  if (std::size_t(layout.cols) * std::size_t(layout.rows) != source.frame_count)
    throw std::invalid_argument("lattice: " + std::to_string(source.frame_count) + " frames do not fill a " +
                                std::to_string(layout.cols) + " x " + std::to_string(layout.rows) +
                                " lattice");
  return layout;
}

// Node k is lattice node (k % node_cols, k / node_cols).
std::map<Position, std::uint32_t> number_nodes(const std::vector<int>& nc, const std::vector<int>& nr) {
  std::map<Position, std::uint32_t> node_of;
  for (std::size_t j = 0; j < nr.size(); ++j)
    for (std::size_t i = 0; i < nc.size(); ++i) node_of[{nc[i], nr[j]}] = std::uint32_t(j * nc.size() + i);
  return node_of;
}

// The view at (u, v) in its cell (0..1 from the cell's first corner), as a
// target of the lower triangle (u + v <= 1) or the upper one.
FaceTarget cell_target(const Camera& camera, double u, double v) {
  FaceTarget t;
  t.camera = camera;
  if (u + v <= 1) {
    t.t = weight(u);
    t.t2 = weight(v);
  } else {
    t.t = weight(1 - u);
    t.t2 = weight(1 - v);
  }
  if (std::uint64_t(t.t) + t.t2 > bs::kTOne) t.t2 = bs::kTOne - t.t;
  return t;
}

// Two triangles per cell; each view goes to the first triangle holding it,
// and nodes to none.
std::vector<Triangle> lattice_triangles(const FrameSource& source, const LatticeLayout& layout,
                                        const std::vector<int>& nc, const std::vector<int>& nr,
                                        const std::map<Position, std::uint32_t>& node_of) {
  std::vector<Triangle> triangles;
  std::vector<std::uint8_t> placed(source.frame_count, 0);
  for (const auto& [pos, node] : node_of) placed[layout.at.at(pos)] = 1;
  for (std::size_t j = 0; j + 1 < nr.size(); ++j)
    for (std::size_t i = 0; i + 1 < nc.size(); ++i) {
      const int c0 = nc[i], c1 = nc[i + 1], r0 = nr[j], r1 = nr[j + 1];
      Triangle lower{{{c0, r0}, {c1, r0}, {c0, r1}}, {}, {}};
      Triangle upper{{{c1, r1}, {c0, r1}, {c1, r0}}, {}, {}};
      for (int r = r0; r <= r1; ++r)
        for (int c = c0; c <= c1; ++c) {
          const std::size_t f = layout.at.at({c, r});
          if (placed[f]) continue;
          const double u = double(c - c0) / (c1 - c0), v = double(r - r0) / (r1 - r0);
          Triangle& tri = u + v <= 1 ? lower : upper;
          tri.frames.push_back(f);
          tri.targets.push_back(cell_target(source.camera(f), u, v));
          placed[f] = 1;
        }
      triangles.push_back(std::move(lower));
      triangles.push_back(std::move(upper));
    }
  return triangles;
}

// What writing the lattice needs at hand: the writer, the layout, and the
// node images, which stay loaded (a lattice's nodes are few).
struct LatticeWriter {
  const FrameSource& source;
  const LatticeSettings& settings;
  const LatticeLayout& layout;
  const std::map<Position, std::uint32_t>& node_of;
  bs::StreamWriter& writer;
  LatticeStats& stats;
  const EncodeProgress& progress;
  std::vector<RgbImage> colors;
  std::vector<DepthImage> depths;
  std::vector<bs::NodeGeometry> geometry;  // by node id, with planar_geometry
  double unit = 1;
  std::size_t done = 0;

  void frame_written() {
    if (progress) progress(++done, source.frame_count);
  }

  void write_node(const Position& pos, std::uint32_t id) {
    const std::size_t f = layout.at.at(pos);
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
    frame_written();
  }

  // Each node's geometry, judged in the cameras of the triangles it is a
  // corner of: their other corners and their first view.
  void write_geometry(const std::vector<Triangle>& triangles) {
    std::vector<const DepthImage*> all;
    for (const DepthImage& d : depths) all.push_back(&d);
    unit = geometry_unit(all);
    NodeGeometrySettings gs;
    gs.threshold_px = settings.arc.threshold_px;
    gs.max_block_log2 = settings.geometry_max_block_log2;
    gs.unit = unit;
    geometry.resize(node_of.size());
    for (const auto& [pos, id] : node_of) {
      std::vector<Camera> targets;
      for (const Triangle& tri : triangles) {
        bool corner = false;
        for (int s = 0; s < 3; ++s) corner |= Position{tri.corner[s][0], tri.corner[s][1]} == pos;
        if (!corner) continue;
        for (int s = 0; s < 3; ++s)
          if (Position{tri.corner[s][0], tri.corner[s][1]} != pos)
            targets.push_back(source.camera(layout.at.at({tri.corner[s][0], tri.corner[s][1]})));
        if (!tri.targets.empty()) targets.push_back(tri.targets.front().camera);
      }
      NodeGeometryStats gstats;
      bs::NodeGeometry fitted = encode_node_geometry(
          {&colors[id], &depths[id], source.camera(layout.at.at(pos))}, targets, gs, gstats);
      fitted.node_id = id;
      bs::write_geometry(fitted, std::uint32_t(source.width), std::uint32_t(source.height), &geometry[id]);
      const std::size_t before = writer.size();
      writer.geometry(geometry[id]);
      stats.bytes_maps += writer.size() - before;
      stats.blocks += geometry[id].blocks.size();
    }
  }

  // The triangle as a planar face over its nodes' geometry, if every
  // camera's params fit the syntax.
  bool planar_face(const std::vector<SourceView>& sources, const Triangle& tri, bs::Face& face,
                   std::vector<std::vector<bs::ProjectiveParams>>& frames) const {
    face.source_count = 3;
    face.motion_model = bs::kMotionModelPlanar;
    face.max_block_log2 = 0;
    for (int s = 0; s < 3; ++s)
      for (int j = 0; j < 3; ++j)
        if (!planar_params(sources[std::size_t(s)].camera, sources[std::size_t(j)].camera, unit,
                           face.endpoints[std::size_t(s)][std::size_t(j)]))
          return false;
    for (const FaceTarget& t : tri.targets) {
      std::vector<bs::ProjectiveParams> params(3);
      for (int s = 0; s < 3; ++s)
        if (!planar_params(sources[std::size_t(s)].camera, t.camera, unit, params[std::size_t(s)]))
          return false;
      frames.push_back(std::move(params));
    }
    return true;
  }

  void write_triangle(const Triangle& tri, std::uint32_t face_id) {
    std::vector<SourceView> sources;
    std::uint32_t ids[3];
    for (int s = 0; s < 3; ++s) {
      const Position corner{tri.corner[s][0], tri.corner[s][1]};
      ids[s] = node_of.at(corner);
      sources.push_back({&colors[ids[s]], &depths[ids[s]], source.camera(layout.at.at(corner))});
    }
    bs::Face planar;
    std::vector<std::vector<bs::ProjectiveParams>> planar_frames;
    if (!geometry.empty() && planar_face(sources, tri, planar, planar_frames)) {
      planar.face_id = face_id;
      planar.node_ids = {ids[0], ids[1], ids[2]};
      const std::size_t before = writer.size();
      writer.face(planar, settings.zstd_level);
      stats.bytes_maps += writer.size() - before;
      FrameParamCoder coder(planar, source.width, source.height);
      for (std::size_t i = 0; i < tri.frames.size(); ++i) {
        bs::FrameRecord record = bs::face_frame(std::uint32_t(tri.frames[i]), face_id, tri.targets[i].t,
                                                planar_frames[i], tri.targets[i].t2);
        record.params_coded = true;
        record.param_shifts = coder.code(record.t, record.t2, record.projective);
        writer.frame(record);
        frame_written();
      }
      return;
    }
    const FaceEncoding enc = encode_projective_face(sources, tri.targets, settings.arc);
    bs::Face face = enc.face;
    face.face_id = face_id;
    face.node_ids = {ids[0], ids[1], ids[2]};
    const std::size_t before = writer.size();
    writer.face(face, settings.zstd_level);
    stats.bytes_maps += writer.size() - before;
    stats.blocks += face.blocks.size();
    for (std::size_t i = 0; i < tri.frames.size(); ++i) {
      writer.frame(bs::face_frame(std::uint32_t(tri.frames[i]), face.face_id, tri.targets[i].t,
                                  enc.projective[i], tri.targets[i].t2));
      frame_written();
    }
  }
};

}  // namespace

std::vector<std::uint8_t> encode_lattice(const FrameSource& source, const LatticeSettings& settings,
                                         LatticeStats& stats, const EncodeProgress& progress) {
  const auto start = std::chrono::steady_clock::now();
  stats = LatticeStats{};
  if (!source.lattice) throw std::invalid_argument("lattice: the frames have no lattice positions");
  if (settings.step < 1) throw std::invalid_argument("lattice: the step must be at least 1");
  const LatticeLayout layout = lattice_layout(source);
  const std::vector<int> nc = node_positions(layout.cols, settings.step);
  const std::vector<int> nr = node_positions(layout.rows, settings.step);
  stats.cols = layout.cols;
  stats.rows = layout.rows;
  stats.node_cols = int(nc.size());
  stats.node_rows = int(nr.size());
  if (nc.size() < 2 || nr.size() < 2)
    throw std::invalid_argument("lattice: needs at least 2 x 2 positions for triangles");
  const std::map<Position, std::uint32_t> node_of = number_nodes(nc, nr);
  const std::vector<Triangle> triangles = lattice_triangles(source, layout, nc, nr, node_of);

  // Nodes first (all of them: every face needs three), then each triangle
  // and its frames.
  bs::StreamWriter writer(
      sequence_header(source, settings.fps_num, settings.fps_den, node_of.size(), triangles.size()));
  LatticeWriter out{source, settings, layout, node_of, writer, stats, progress, {}, {}, {}, 1.0, 0};
  out.colors.resize(node_of.size());
  out.depths.resize(node_of.size());
  for (const auto& [pos, id] : node_of) out.write_node(pos, id);
  if (settings.planar_geometry) out.write_geometry(triangles);
  for (std::size_t k = 0; k < triangles.size(); ++k) out.write_triangle(triangles[k], std::uint32_t(k));
  std::vector<std::uint8_t> bytes = writer.finish();
  stats.nodes = node_of.size();
  stats.faces = triangles.size();
  stats.bytes_total = bytes.size();
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return bytes;
}

}  // namespace mm::enc
