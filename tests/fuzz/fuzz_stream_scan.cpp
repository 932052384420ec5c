// libFuzzer target: the container (mm::bs::scan_stream, spec.md 3), then
// read_node / read_face on every chunk it found, whether or not the scan
// succeeded. The input is scanned as it is (checksums checked), then again
// with its checksums repaired so that mutations reach the record parsers.
#include <cstdlib>
#include <string>

#include "fuzz_decode.h"

namespace {

void scan(const std::uint8_t* data, std::size_t size) {
  mm::bs::StreamMap map;
  std::string error;
  if (!mm::bs::scan_stream(data, size, map, error) && error.empty())
    mm::fuzz::fail("scan_stream failed without a message");
  for (std::uint32_t id = 0; id < map.nodes.size(); ++id) {
    if (!map.nodes[id].payload) continue;
    mm::bs::Node node;
    if (mm::bs::read_node(map.nodes[id], node, error) && node.node_id != id)
      mm::fuzz::fail("read_node disagrees with scan_stream about a node's id");
  }
  // A block list's buffers grow with the frame: parse faces of small frames
  // only, as a decoder with max_pixels would.
  if (std::uint64_t(map.header.width) * map.header.height > mm::fuzz::kMaxPixels) return;
  for (std::uint32_t id = 0; id < map.faces.size(); ++id) {
    if (!map.faces[id].payload) continue;
    mm::bs::Face face;
    if (mm::bs::read_face(map.faces[id], map.header, map.header.node_count, face, error) &&
        face.face_id != id)
      mm::fuzz::fail("read_face disagrees with scan_stream about a face's id");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  scan(data, size);
  auto* copy = static_cast<std::uint8_t*>(std::malloc(size ? size : 1));
  if (!copy) mm::fuzz::fail("out of memory copying the input");
  if (size) std::memcpy(copy, data, size);
  mm::fuzz::repair_checksums(copy, size);
  if (std::memcmp(copy, data, size) != 0) scan(copy, size);
  std::free(copy);
  return 0;
}
