// Procedural albedo textures. Integer hashing keeps them identical on every
// machine; features are 1-10 cm across so at the default sizes they span a few
// pixels, enough detail that misplaced pixels show in PSNR.
#pragma once

#include <glm/glm.hpp>

namespace mm::scene {

enum Material : int {
  kFloorTiles,
  kBrickWall,
  kGalleryWall,  // the back wall, hung with paintings
  kCeiling,
  kWoodPedestal,
  kMarble,
  kCheckerBall,
  kBrass,
  kRedRope,
  kBlueVase,
};

// Albedo in [0, 1] for a surface point given its texture coordinates (metres).
glm::dvec3 albedo(int material, glm::dvec2 surface, int face);

}  // namespace mm::scene
