// Terrain inputs (ESRI ASCII grids, the canyon, OcTree building) and the exact libccd
// check of plans.
#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <iterator>

#include <octomap/OcTree.h>

#include <random>

#include "dmoc/planner/map/distance_field.hpp"
#include "dmoc/planner/verify/exact_check.hpp"
#include "dmoc/terrain/terrain.hpp"

namespace {

using namespace dmoc;

const std::string kGoodDem =
    "ncols 4\n"
    "nrows 3\n"
    "xllcorner 10.0\n"
    "yllcorner 20.0\n"
    "cellsize 2.0\n"
    "NODATA_value -9999\n"
    "1 2 3 4\n"
    "5 -9999 7 8\n"
    "9 10 11 12\n";

TEST(EsriAscii, ParsesHeaderRowsAndOrientation) {
  terrain::HeightGrid grid;
  const terrain::ParseResult result = terrain::parse_esri_ascii(kGoodDem, "good.asc", grid);
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(grid.columns, 4);
  EXPECT_EQ(grid.rows, 3);
  EXPECT_EQ(grid.x_center0, 11.0);  // corner + half a cell
  EXPECT_EQ(grid.y_center0, 21.0);
  EXPECT_EQ(grid.at(0, 2), 1.0);  // first data row is the north
  EXPECT_EQ(grid.at(3, 0), 12.0);
  // The NODATA cell is the mean of its four valid neighbours (2, 10, 5, 7).
  EXPECT_EQ(result.nodata_cells, 1);
  EXPECT_DOUBLE_EQ(grid.at(1, 1), (2.0 + 10.0 + 5.0 + 7.0) / 4.0);
  EXPECT_DOUBLE_EQ(grid.height(11.0 + 2.0, 21.0), 10.0);
  EXPECT_DOUBLE_EQ(grid.height(12.0, 21.0), 9.5);  // bilinear
}

TEST(EsriAscii, CenterHeaderKeysAndCaseAreAccepted) {
  terrain::HeightGrid grid;
  const std::string text = "NCOLS 2\nNROWS 1\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 1\n3 4\n";
  ASSERT_TRUE(terrain::parse_esri_ascii(text, "c.asc", grid).ok);
  EXPECT_EQ(grid.x_center0, 0.0);
  EXPECT_EQ(grid.at(1, 0), 4.0);
}

TEST(EsriAscii, MalformedFilesGiveTheLineAndTheReason) {
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"ncols 4\nnrows 3\nxllcorner 10\nyllcorner 20\ncellsize 2\n1 2 3 4\n5 6 7 8\n",
       "bad.asc:8: truncated: 2 of nrows = 3 rows"},
      {"ncols 4\nnrows 3\nxllcorner 10\n", "bad.asc:4: missing data"},
      {"ncols four\nnrows 3\n", "bad.asc:1: header value 'four' of 'ncols' is not a number"},
      {"ncols 4\nrows 3\n", "bad.asc:2: unknown header key 'rows'"},
      {"ncols 4\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n",
       "bad.asc:6: row 1 has 3 values, expected ncols = 4"},
      {"ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 x\n",
       "bad.asc:6: value 'x' in row 1 is not a number"},
      {"ncols 2\nnrows 1\nyllcorner 0\ncellsize 1\n1 2\n", "xllcorner or xllcenter is missing"},
      {"ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 0\n1 2\n",
       "cellsize must be positive"},
      {"ncols 1\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\nNODATA_value 5\n5\n",
       "every cell is NODATA"},
      // A header of 10^18 cells over one value: refused, nothing allocated.
      {"ncols 1000000000\nnrows 1000000000\nxllcorner 0\nyllcorner 0\ncellsize 1\n5\n",
       "possible values (truncated, or a wrong header)"},
  };
  for (const Case& c : cases) {
    terrain::HeightGrid grid;
    const terrain::ParseResult result = terrain::parse_esri_ascii(c.text, "bad.asc", grid);
    EXPECT_FALSE(result.ok) << c.text;
    EXPECT_NE(result.error.find(c.expected), std::string::npos)
        << "error: " << result.error << "\nexpected: " << c.expected;
  }
}

TEST(Terrain, RidgesAreSeededWithTheirLowestPointAtZero) {
  terrain::RidgesParameters r;
  r.length = 400.0;
  r.width = 60.0;
  r.cellsize = 4.0;
  r.seed = 3;
  const terrain::HeightGrid a = terrain::make_ridges(r), b = terrain::make_ridges(r);
  r.seed = 4;
  const terrain::HeightGrid c = terrain::make_ridges(r);
  ASSERT_EQ(a.columns, 101);
  ASSERT_EQ(a.rows, 16);
  EXPECT_EQ(a.z, b.z);  // the same seed, the same country
  EXPECT_NE(a.z, c.z);
  EXPECT_DOUBLE_EQ(*std::min_element(a.z.begin(), a.z.end()), 0.0);
  // Three crests of 14-26 m over valleys of +-8 m: the highest point stands well above.
  EXPECT_GT(*std::max_element(a.z.begin(), a.z.end()), 25.0);
}

TEST(Terrain, OctreeHasGroundBelowAndFreeSpaceAbove) {
  terrain::HeightGrid grid;
  ASSERT_TRUE(terrain::parse_esri_ascii(kGoodDem, "good.asc", grid).ok);
  terrain::OctreeOptions options;
  options.resolution = 0.5;
  options.z_min = -2.0;
  options.z_max = 16.0;
  const auto tree = terrain::build_octree(grid, options);
  auto occupied = [&](double x, double y, double z) {
    const octomap::OcTreeNode* node = tree->search(x, y, z);
    return node && tree->isNodeOccupied(node);
  };
  auto known_free = [&](double x, double y, double z) {
    const octomap::OcTreeNode* node = tree->search(x, y, z);
    return node && !tree->isNodeOccupied(node);
  };
  // Near (17.25, 21.25) the ground is ~12 m (south-east corner).
  const double ground = grid.height(17.25, 21.25);
  EXPECT_TRUE(occupied(17.25, 21.25, ground - 0.6));
  EXPECT_TRUE(known_free(17.25, 21.25, ground + 0.6));
  EXPECT_TRUE(occupied(11.25, 25.25, -1.75));
  EXPECT_TRUE(known_free(11.25, 25.25, 15.75));
}

TEST(Terrain, AZRangeThatCutsTheTerrainIsToldWithTheNumbers) {
  terrain::HeightGrid grid;
  grid.columns = 4;
  grid.rows = 1;
  grid.z = {-4.0, 0.0, 5.0, 12.0};
  terrain::OctreeOptions options;
  options.z_min = -2.0;
  options.z_max = 10.0;
  const terrain::ZRangeFit fit = terrain::fit_z_range(grid, options);
  EXPECT_EQ(fit.cells, 4);
  EXPECT_EQ(fit.cells_above, 1);
  EXPECT_EQ(fit.cells_below, 1);
  EXPECT_EQ(fit.lowest, -4.0);
  EXPECT_EQ(fit.highest, 12.0);
  EXPECT_EQ(terrain::z_range_warning(fit, options),
            "the terrain spans z in [-4.00, 12.00] m; the z range [-2.00, 10.00] m cuts 1 of 4 "
            "cells flat at z_max and leaves 1 without ground (below z_min)");
  options.z_min = -5.0;
  options.z_max = 40.0;
  EXPECT_FALSE(terrain::fit_z_range(grid, options).clipped());
  EXPECT_EQ(terrain::z_range_warning(terrain::fit_z_range(grid, options), options), "");
}

TEST(Terrain, MapsBuiltElsewhereLoadAsTheyAre) {
  terrain::HeightGrid grid;
  ASSERT_TRUE(terrain::parse_esri_ascii(kGoodDem, "good.asc", grid).ok);
  const auto tree = terrain::build_octree(grid, terrain::OctreeOptions{});
  const std::string dir = ::testing::TempDir();
  ASSERT_TRUE(tree->writeBinaryConst(dir + "/map.bt"));
  ASSERT_TRUE(tree->write(dir + "/map.ot"));
  for (const char* name : {"/map.bt", "/map.ot"}) {
    std::string error;
    ::testing::internal::CaptureStderr();  // OctoMap's own .ot reader prints here
    const auto loaded = terrain::load_octree(dir + name, error);
    EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << name;
    ASSERT_TRUE(loaded) << error;
    EXPECT_EQ(loaded->getResolution(), tree->getResolution());
    EXPECT_EQ(loaded->getNumLeafNodes(), tree->getNumLeafNodes());
    const octomap::OcTreeNode* node = loaded->search(17.25, 21.25, -1.0);
    ASSERT_NE(node, nullptr);
    EXPECT_TRUE(loaded->isNodeOccupied(node));
  }
  std::string error;
  EXPECT_EQ(terrain::load_octree(dir + "/missing.bt", error), nullptr);
  EXPECT_NE(error.find("not a readable"), std::string::npos);
  // A .ot of another tree type, or cut short, says so.
  {
    std::ofstream other(dir + "/other.ot");
    other << "# Octomap OcTree file\nid ColorOcTree\nsize 1\nres 0.1\ndata\n";
  }
  EXPECT_EQ(terrain::load_octree(dir + "/other.ot", error), nullptr);
  EXPECT_NE(error.find("id ColorOcTree"), std::string::npos) << error;
  {
    std::ifstream whole(dir + "/map.ot", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(whole)),
                            std::istreambuf_iterator<char>());
    std::ofstream cut(dir + "/cut.ot", std::ios::binary);
    cut << bytes.substr(0, bytes.find("data\n") + 5 + 40);
  }
  EXPECT_EQ(terrain::load_octree(dir + "/cut.ot", error), nullptr);
  EXPECT_NE(error.find("truncated"), std::string::npos) << error;
}

TEST(Terrain, PruningAsTheSweepGoesBuildsTheSameMap) {
  // Rough country of 160 x 40 m at 1 m, 0-40 m high: ~270k voxels, pruned every ~1000 (a
  // strip of 1 column) against only at the end.
  terrain::RidgesParameters r;
  r.length = 160.0;
  r.width = 40.0;
  r.ridges = 2;
  r.cellsize = 1.0;
  const terrain::HeightGrid grid = terrain::make_ridges(r);
  terrain::OctreeOptions at_the_end, in_strips;
  at_the_end.resolution = in_strips.resolution = 1.0;
  at_the_end.z_min = in_strips.z_min = -1.0;
  at_the_end.z_max = in_strips.z_max = 41.0;
  at_the_end.prune_strip_voxels = 0.0;
  in_strips.prune_strip_voxels = 1000.0;
  const auto a = terrain::build_octree(grid, at_the_end);
  const auto b = terrain::build_octree(grid, in_strips);
  const std::string dir = ::testing::TempDir();
  ASSERT_TRUE(terrain::write_binary_octree(*a, dir + "/at_the_end.bt"));
  ASSERT_TRUE(terrain::write_binary_octree(*b, dir + "/in_strips.bt"));
  auto bytes = [](const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  };
  EXPECT_GT(a->getNumLeafNodes(), 1000u);
  EXPECT_EQ(a->getNumLeafNodes(), b->getNumLeafNodes());
  EXPECT_EQ(bytes(dir + "/at_the_end.bt"), bytes(dir + "/in_strips.bt"));
}

TEST(Terrain, TheSurfaceShellGivesTheVolumesFieldAndExactClearance) {
  // Rough country with steep flanks, 120 x 40 m at 0.5 m, 0-30 m high: the shell (2 m
  // deep, watertight on slopes) against the whole volume.
  terrain::RidgesParameters r;
  r.length = 120.0;
  r.width = 40.0;
  r.ridges = 2;
  r.ridge_width = 6.0;
  r.cellsize = 0.5;
  const terrain::HeightGrid grid = terrain::make_ridges(r);
  terrain::OctreeOptions volume, shell;
  volume.resolution = shell.resolution = 0.5;
  volume.z_min = shell.z_min = -1.0;
  volume.z_max = shell.z_max = 40.0;
  shell.shell_depth = 2.0;
  const auto full = terrain::build_octree(grid, volume);
  const auto surface = terrain::build_octree(grid, shell);
  // The shell stores no free space, and only ground the volume has.
  std::size_t shell_voxels = 0;
  for (auto it = surface->begin_leafs(), end = surface->end_leafs(); it != end; ++it) {
    ASSERT_TRUE(surface->isNodeOccupied(*it));
    const octomap::OcTreeNode* node = full->search(it.getCoordinate());
    ASSERT_TRUE(node && full->isNodeOccupied(node));
    shell_voxels += static_cast<std::size_t>(std::lround(std::pow(it.getSize() / 0.5, 3)));
  }
  std::size_t volume_voxels = 0;
  for (auto it = full->begin_leafs(), end = full->end_leafs(); it != end; ++it)
    volume_voxels += static_cast<std::size_t>(std::lround(std::pow(it.getSize() / 0.5, 3)));
  EXPECT_LT(5 * shell_voxels, volume_voxels);
  // The field with its columns filled is the volume's, sample for sample, the box's top
  // below the highest crest included.
  for (double top : {40.0, 12.0}) {
    const Vector3 low(0.0, -20.0, -1.0), high(120.0, 20.0, top);
    const auto a = planner::SignedDistanceField::from_octree(*full, low, high);
    const auto b = planner::SignedDistanceField::from_octree(*surface, low, high, 0.0, false, true);
    ASSERT_EQ(a.samples().size(), b.samples().size());
    EXPECT_TRUE(a.samples() == b.samples()) << top;
    // Without the fill the ground under the shell reads as free.
    const auto hollow = planner::SignedDistanceField::from_octree(*surface, low, high);
    EXPECT_FALSE(a.samples() == hollow.samples());
  }
  // The exact clearance of a hull near the ground (within 3 m, above and 1 m into it) is
  // the same on both maps. Crests above z_max (cut flat there) included.
  BodyGeometry body;
  body.hull_vertex_count = 8;
  for (int v = 0; v < 8; ++v)
    body.hull_vertices[v] = Vector3(v & 1 ? 0.4 : -0.3, v & 2 ? 0.2 : -0.2, v & 4 ? 0.15 : -0.15);
  planner::ExactCheckOptions within;
  within.search_radius = 3.0;
  std::mt19937 random(5);
  std::uniform_real_distribution<double> along(5.0, 115.0), across(-15.0, 15.0), up(-1.0, 3.0);
  for (int i = 0; i < 200; ++i) {
    const double x = along(random), y = across(random);
    const Vector3 p(x, y, grid.height(x, y) + up(random));
    const double a = planner::hull_clearance(*full, body, Matrix3::Identity(), p, within);
    const double b = planner::hull_clearance(*surface, body, Matrix3::Identity(), p, within);
    // libccd's tolerance on other voxel boxes (the volume's are pruned into larger cubes);
    // a penetration's depth depends on the boxes, its sign does not.
    if (a > 0.0) {
      EXPECT_NEAR(a, b, 1e-3) << p.transpose();
    } else {
      EXPECT_LE(b, 0.0) << p.transpose();
    }
  }
}

TEST(Terrain, BinaryMapsAreWrittenAsOctoMapWritesThemAndQuietly) {
  terrain::HeightGrid grid;
  ASSERT_TRUE(terrain::parse_esri_ascii(kGoodDem, "good.asc", grid).ok);
  auto ours = terrain::build_octree(grid, terrain::OctreeOptions{});
  auto theirs = terrain::build_octree(grid, terrain::OctreeOptions{});
  const std::string dir = ::testing::TempDir();
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(terrain::write_binary_octree(*ours, dir + "/ours.bt"));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(theirs->writeBinary(dir + "/theirs.bt"));
  ::testing::internal::GetCapturedStderr();  // OctoMap's "Writing ... done."
  // The same bytes after the header; OctoMap reads ours as its own.
  auto data = [](const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(file)),
                            std::istreambuf_iterator<char>());
    return bytes.substr(bytes.find("\ndata\n") + 6);
  };
  EXPECT_EQ(data(dir + "/ours.bt"), data(dir + "/theirs.bt"));
  octomap::OcTree read_back(0.1);
  ::testing::internal::CaptureStderr();
  ASSERT_TRUE(read_back.readBinary(dir + "/ours.bt"));
  ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(read_back.getResolution(), ours->getResolution());
  EXPECT_EQ(read_back.getNumLeafNodes(), ours->getNumLeafNodes());
  EXPECT_FALSE(terrain::write_binary_octree(*ours, dir + "/no/such/dir/map.bt"));
}

TEST(Terrain, OctreeDataThatWouldRecurseWithoutEndIsRefused) {
  // OctoMap's readers recurse on the bytes they are given: every child flag set, cut
  // short, recursed without end (a stack overflow under ASan). Checked first instead.
  const std::string all_children_ot(5 * 10, '\xff');  // 10 nodes of 4 + 1 bytes
  EXPECT_STREQ(terrain::check_octree_data(all_children_ot, false), "truncated");
  const std::string all_children_bt(2 * 10, '\xff');
  EXPECT_STREQ(terrain::check_octree_data(all_children_bt, true), "truncated");
  // A chain of nodes with one child each, 20 deep: deeper than a tree of depth 16.
  std::string chain;
  for (int i = 0; i < 20; ++i)
    chain += std::string(4, '\0') + '\x01';
  chain += std::string(5, '\0');
  EXPECT_STREQ(terrain::check_octree_data(chain, false), "deeper than an OcTree can be");
  // A whole tree: a root with two leaf children (.ot), and a binary root of leaves only.
  const std::string whole = std::string(4, '\0') + '\x03' + std::string(10, '\0');
  EXPECT_EQ(terrain::check_octree_data(whole, false), nullptr);
  EXPECT_EQ(terrain::check_octree_data(std::string("\x55\x5a", 2), true), nullptr);
  EXPECT_STREQ(terrain::check_octree_data("", true), "truncated");
}

TEST(Terrain, CanyonHasAFloorWallsAndBends) {
  terrain::CanyonParameters canyon;
  const terrain::HeightGrid grid = terrain::make_canyon(canyon);
  for (double x : {0.0, 30.0, 60.0, 90.0, 120.0}) {
    const double centre = terrain::canyon_centre_y(canyon, x);
    EXPECT_NEAR(grid.height(x, centre), 0.0, 1e-9) << x;  // floor
    EXPECT_GT(grid.height(x, centre + 0.5 * canyon.width + canyon.depth * canyon.wall_slope + 1.0),
              canyon.depth - 1e-9);  // plateau
  }
  EXPECT_GT(std::abs(terrain::canyon_centre_y(canyon, 30.0)), 5.0);  // it bends
  EXPECT_GT(grid.height(-10.0, 0.0), canyon.depth - 1e-9);           // closed ends
}

// A single occupied voxel and a box-shaped hull: the libccd distance against brute force.
TEST(ExactCheck, DistanceMatchesBruteForceOnSimpleShapes) {
  octomap::OcTree tree(0.5);
  tree.updateNode(octomap::point3d(0.25, 0.25, 0.25), true);
  BodyGeometry body;
  const double a = 0.4, b = 0.2, c = 0.1;  // half extents
  for (int i = 0; i < 8; ++i) {
    body.hull_vertices[i] = Vector3(i & 1 ? a : -a, i & 2 ? b : -b, i & 4 ? c : -c);
  }
  body.hull_vertex_count = 8;
  std::mt19937 random(6);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  planner::ExactCheckOptions options;
  options.tolerance = 1e-4;
  for (int trial = 0; trial < 40; ++trial) {
    const Matrix3 R = so3::exp(1.5 * Vector3(uniform(random), uniform(random), uniform(random)));
    const Vector3 p = Vector3(0.25, 0.25, 0.25) +
                      1.6 * Vector3(uniform(random), uniform(random), uniform(random));
    const double clearance = planner::hull_clearance(tree, body, R, p, options);
    // Brute force: dense samples on the hull surface, closed-form distance to the voxel.
    double brute = 1e9;
    const int n = 40;
    for (int face = 0; face < 6; ++face) {
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          const double s = -1.0 + 2.0 * i / n, t = -1.0 + 2.0 * j / n;
          const double sign = face % 2 ? 1.0 : -1.0;
          Vector3 local;
          if (face / 2 == 0)
            local = Vector3(sign * a, s * b, t * c);
          else if (face / 2 == 1)
            local = Vector3(s * a, sign * b, t * c);
          else
            local = Vector3(s * a, t * b, sign * c);
          const Vector3 w = p + R * local;
          const Vector3 outside =
              ((w - Vector3(0.25, 0.25, 0.25)).cwiseAbs() - Vector3::Constant(0.25)).cwiseMax(0.0);
          brute = std::min(brute, outside.norm());
        }
      }
    }
    if (brute > 1e-9) {
      // Sampling overestimates by at most half a sample spacing.
      EXPECT_LE(clearance, brute + 1e-3) << trial;
      EXPECT_GE(clearance, brute - 2.0 * a / n - 1e-3) << trial;
    } else {
      EXPECT_LE(clearance, 1e-3) << trial;  // touching or penetrating
    }
  }
}

TEST(ExactCheck, PlanThroughAWallIsFlagged) {
  octomap::OcTree tree(0.25);
  for (double y = -2.0; y <= 2.0; y += 0.25)
    for (double z = -2.0; z <= 2.0; z += 0.25)
      tree.updateNode(octomap::point3d(5.125, y, z), true);
  BodyGeometry body;
  for (int i = 0; i < 8; ++i)
    body.hull_vertices[i] = 0.2 * Vector3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  body.hull_vertex_count = 8;
  planner::Trajectory x(10);
  x.N = 10;
  x.h = 0.1;
  for (int k = 0; k <= 10; ++k)
    x.knots[k].p = Vector3(k, 0.0, 0.0);
  for (int k = 0; k < 10; ++k)
    x.Omega[k].setZero();
  const planner::ExactCheckResult crossing = planner::check_plan(x, body, tree, 0.3);
  EXPECT_FALSE(crossing.ok);
  EXPECT_LT(crossing.min_clearance, 0.0);
  // The inflated hull reaches the wall face (x = 5) when p_x + 0.2 + 0.3 >= 5.
  EXPECT_NEAR(crossing.first_violation_time, 0.45, 0.1 / 4 + 1e-9);
  // Stopping short of the wall: clear, and the minimum is at the last knot.
  for (int k = 0; k <= 10; ++k)
    x.knots[k].p = Vector3(0.4 * k, 0.0, 0.0);
  const planner::ExactCheckResult short_of = planner::check_plan(x, body, tree, 0.3);
  EXPECT_TRUE(short_of.ok);
  EXPECT_NEAR(short_of.min_clearance, 5.0 - 4.0 - 0.2, 2e-3);
  EXPECT_NEAR(short_of.min_clearance_time, 1.0, 1e-12);
}

TEST(ExactCheck, PosesFarOffTheMapAreFlaggedNotCrashed) {
  // The OcTree's keys span +-32768 voxels (+-16.4 km at 0.5 m): a pose beyond them once
  // crashed the check (the bbx iterator's keys wrapped).
  octomap::OcTree tree(0.5);
  tree.updateNode(octomap::point3d(0.25, 0.25, 0.25), true);
  BodyGeometry body;
  for (int i = 0; i < 8; ++i)
    body.hull_vertices[i] = 0.2 * Vector3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1);
  body.hull_vertex_count = 8;
  const planner::ExactCheckOptions options;
  for (const Vector3& p : {Vector3(2e4, 0, 0), Vector3(0, -2e4, 3), Vector3(1e300, 0, 0),
                           Vector3(0, 0, -1e300), Vector3(16383.0, 0, 0)}) {
    bool outside = false;
    const double clearance =
        planner::hull_clearance(tree, body, Matrix3::Identity(), p, options, nullptr, &outside);
    EXPECT_TRUE(outside) << p.transpose();
    EXPECT_EQ(clearance, options.search_radius) << p.transpose();  // nothing known there
  }
  bool outside = false;
  const double near = planner::hull_clearance(tree, body, Matrix3::Identity(),
                                              Vector3(1.5, 0.25, 0.25), options, nullptr, &outside);
  EXPECT_FALSE(outside);
  EXPECT_NEAR(near, 1.5 - 0.2 - 0.5, 2e-3);
  // A plan that leaves the key range is not ok, whatever its clearance.
  planner::Trajectory x(4);
  x.N = 4;
  x.h = 0.5;
  for (int k = 0; k <= 4; ++k)
    x.knots[k].p = Vector3(2.0 + 1e4 * k, 0.0, 0.0);
  for (int k = 0; k < 4; ++k)
    x.Omega[k].setZero();
  const planner::ExactCheckResult far = planner::check_plan(x, body, tree, 0.3);
  EXPECT_TRUE(far.outside_map);
  EXPECT_FALSE(far.ok);
}

}  // namespace
