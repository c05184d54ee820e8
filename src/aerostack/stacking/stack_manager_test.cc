#include "aerostack/stacking/stack_manager.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <vector>

#include "aerostack/testing/motion_frames.h"
#include "aerostack/util/error.h"
#include "aerostack/util/options.h"

namespace aerostack {
namespace {

// ------------------------------------------------------------- builders

struct Track {
  int64_t id;
  cv::Point2d position;
  cv::Point2d velocity;
  int cluster;
};

// A MotionFrame from hand-placed vectors; each cluster's statistics are
// computed here as motion detection defines them (METHOD.md item 3): box of
// the members padded by 2 px, median velocity, ROI = oriented box extended by
// `roi_along` px forward and backward and `roi_across` px to each side.
MotionFrame MakeFrame(int index, const std::vector<Track>& tracks, double roi_along = 8,
                      double roi_across = 3) {
  MotionFrame f;
  f.frame_index = index;
  f.registered = true;
  int clusters = 0;
  for (const Track& t : tracks) clusters = std::max(clusters, t.cluster + 1);
  f.clusters.resize(static_cast<size_t>(clusters));
  for (const Track& t : tracks) {
    MotionVector v;
    v.track_id = t.id;
    v.position = t.position;
    v.velocity = t.velocity;
    v.direction_rad = std::atan2(t.velocity.y, t.velocity.x);
    v.track_length = 10;
    v.cluster = t.cluster;
    if (t.cluster >= 0) f.clusters[t.cluster].members.push_back(static_cast<int>(f.vectors.size()));
    f.vectors.push_back(v);
  }
  for (MotionCluster& c : f.clusters) {
    std::vector<cv::Point2d> points;
    std::vector<double> vx, vy;
    for (int i : c.members) {
      points.push_back(f.vectors[i].position);
      vx.push_back(f.vectors[i].velocity.x);
      vy.push_back(f.vectors[i].velocity.y);
    }
    std::sort(vx.begin(), vx.end());
    std::sort(vy.begin(), vy.end());
    c.velocity = {vx[vx.size() / 2], vy[vy.size() / 2]};
    c.direction_rad = std::atan2(c.velocity.y, c.velocity.x);
    testing::SetClusterGeometry(points, c.direction_rad, roi_along, roi_across, &c);
  }
  return f;
}

Detection MakeDetection(double x, double y, double w, double h) {
  Detection d;
  d.box = {x, y, w, h};
  d.method = "segmentation";
  d.source = "roi";
  return d;
}

StackingOptions SmallOptions() {
  StackingOptions o;
  o.area_width_px = 20;
  o.area_length_px = 60;
  o.height = 10;
  o.h_min = 4;
  return o;
}

std::set<int64_t> TracksOf(const StackManager& manager, int id) {
  const MasterInfo* m = manager.FindMaster(id);
  return m ? std::set<int64_t>(m->track_ids.begin(), m->track_ids.end()) : std::set<int64_t>();
}

const cv::Mat kGray(200, 300, CV_8UC1, cv::Scalar(60));

// --------------------------------------------------------------- options

TEST(StackingOptionsTest, DefaultsAreValidAndEnumsRoundTrip) {
  StackingOptions o;
  EXPECT_NO_THROW(o.Check());
  for (StackInit i : {StackInit::kDetections, StackInit::kKMeans}) {
    StackInit parsed{};
    ASSERT_TRUE(FromString(ToString(i), &parsed));
    EXPECT_EQ(parsed, i);
  }
  StackInit parsed{};
  EXPECT_FALSE(FromString("random", &parsed));
  OptionSet set(StackingOptions::kSection);
  o.DescribeFields(&set);
  set.SetFromText("init", "kmeans");
  EXPECT_EQ(o.init, StackInit::kKMeans);
  EXPECT_THROW(set.SetFromText("init", "random"), Error);
  // One key per setting: the arrangement is pipeline.stacking's.
  EXPECT_THROW(set.SetFromText("arrangement", "accumulation"), Error);
}

TEST(StackingOptionsTest, HMinAtOrAboveACircularBufferIsRejectedByName) {
  StackingOptions o;
  o.h_min = 50;
  try {
    o.Check();
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("stacking.h_min"), std::string::npos) << e.what();
  }
  o.arrangement = StackArrangement::kAccumulation;  // no buffer limit
  EXPECT_NO_THROW(o.Check());
}

TEST(StackingOptionsTest, BadValuesAreRejected) {
  StackingOptions o;
  o.height = 300;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.min_vectors_per_master = 10;
  o.max_vectors_per_master = 5;
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.area_width_m = 0.3;  // 1 px at 0.3 m/px
  EXPECT_THROW(o.Check(), Error);
  o = {};
  o.area_width_m = 30;
  o.area_length_m = 90;
  EXPECT_EQ(o.AreaWidthPx(), 100);
  EXPECT_EQ(o.AreaLengthPx(), 300);
  o.gsd_m_per_px = 0.0;
  EXPECT_THROW(o.Check(), Error);
}

// ---------------------------------------------------------- association

// Three masters in one cluster, started by detections: A around x=100,
// B around x=120, C around x=140 (y = 100).
std::vector<Track> ThreeMasterTracks() {
  const cv::Point2d v(1.0, 0.0);
  std::vector<Track> t;
  for (int i = 0; i < 3; ++i) t.push_back({1 + i, {100.0, 98.0 + 2 * i}, v, 0});
  for (int i = 0; i < 3; ++i) t.push_back({11 + i, {120.0, 98.0 + 2 * i}, v, 0});
  for (int i = 0; i < 3; ++i) t.push_back({21 + i, {140.0, 98.0 + 2 * i}, v, 0});
  return t;
}

class AssociationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const MotionFrame f0 = MakeFrame(0, ThreeMasterTracks());
    manager_.Update(kGray, f0);
    manager_.InitializeFromDetections(
        {MakeDetection(95, 95, 10, 10), MakeDetection(115, 95, 10, 10),
         MakeDetection(135, 95, 10, 10)},
        f0);
    ASSERT_EQ(manager_.masters().size(), 3u);
    a_ = manager_.MasterOfTrack(1);
    b_ = manager_.MasterOfTrack(11);
    c_ = manager_.MasterOfTrack(21);
  }
  StackingOptions options_ = SmallOptions();
  StackManager manager_{options_};
  int a_ = -1, b_ = -1, c_ = -1;
};

TEST_F(AssociationTest, DetectionsStartOneMasterEachWithTheVectorsInside) {
  EXPECT_EQ(TracksOf(manager_, a_), (std::set<int64_t>{1, 2, 3}));
  EXPECT_EQ(TracksOf(manager_, b_), (std::set<int64_t>{11, 12, 13}));
  EXPECT_EQ(TracksOf(manager_, c_), (std::set<int64_t>{21, 22, 23}));
  const MasterInfo* a = manager_.FindMaster(a_);
  EXPECT_NEAR(a->position.x, 100.0, 1e-9);
  EXPECT_NEAR(a->position.y, 100.0, 1e-9);
  EXPECT_NEAR(a->direction_rad, 0.0, 1e-9);
}

TEST_F(AssociationTest, MajorityOfTheKNearestWins) {
  options_.knn_radius_px = 30;
  StackManager manager(options_);
  auto tracks = ThreeMasterTracks();
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 10, 10), MakeDetection(115, 95, 10, 10),
                                    MakeDetection(135, 95, 10, 10)},
                                   f0);
  // New vector at x=108: its 3 nearest are A's three (distances ~8) even
  // though B's are nearly as close (~12).
  tracks.push_back({100, {108.0, 100.0}, {1.0, 0.0}, 0});
  // New vector at x=113: nearest three are B's (7) - B wins.
  tracks.push_back({101, {113.0, 100.0}, {1.0, 0.0}, 0});
  manager.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager.MasterOfTrack(100), manager.MasterOfTrack(1));
  EXPECT_EQ(manager.MasterOfTrack(101), manager.MasterOfTrack(11));
}

TEST_F(AssociationTest, TwoToOneVoteBeatsTheNearestNeighbour) {
  // Hand-placed voters: new vector at (130, 110). A-vector 2 at distance 1 is
  // nearest, but B-vectors 11 and 12 are the 2nd and 3rd nearest: B gets 2 of
  // 3 votes and wins over the nearest neighbour's master.
  options_.knn_radius_px = 30;
  StackManager manager(options_);
  const cv::Point2d v(1.0, 0.0);
  std::vector<Track> tracks = {{1, {160, 110}, v, 0},  {2, {131, 110}, v, 0},
                               {3, {160, 114}, v, 0},  {11, {130, 113}, v, 0},
                               {12, {127, 110}, v, 0}, {13, {100, 110}, v, 0}};
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  // A: box holding 1, 2, 3 but not B's; B: box holding 11, 12, 13.
  manager.InitializeFromDetections(
      {MakeDetection(131, 108, 30, 8), MakeDetection(99, 109, 31.5, 5)}, f0);
  ASSERT_EQ(TracksOf(manager, manager.MasterOfTrack(1)), (std::set<int64_t>{1, 2, 3}));
  ASSERT_EQ(TracksOf(manager, manager.MasterOfTrack(11)), (std::set<int64_t>{11, 12, 13}));
  tracks.push_back({50, {130, 110}, v, 0});
  manager.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager.MasterOfTrack(50), manager.MasterOfTrack(11));
}

TEST_F(AssociationTest, OneVoteEachGoesToTheNearestNeighboursMaster) {
  options_.knn_radius_px = 35;
  StackManager manager(options_);
  auto tracks = ThreeMasterTracks();
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 10, 10), MakeDetection(115, 95, 10, 10),
                                    MakeDetection(135, 95, 10, 10)},
                                   f0);
  // Remove all but one vector of each master (a master keeps one vector),
  // then add a vector whose nearest one is C's.
  std::vector<Track> kept = {tracks[0], tracks[3], tracks[6]};  // ids 1, 11, 21 at y = 98
  kept.push_back({200, {131.0, 98.0}, {1.0, 0.0}, 0});          // C 9, B 11, A 31: 1-1-1
  kept.push_back({201, {118.0, 98.0}, {1.0, 0.0}, 0});          // B 2, A 18, C 22
  manager.Update(kGray, MakeFrame(1, kept));
  EXPECT_EQ(manager.MasterOfTrack(200), manager.MasterOfTrack(21));
  EXPECT_EQ(manager.MasterOfTrack(201), manager.MasterOfTrack(11));
}

TEST_F(AssociationTest, OtherClusterOrBeyondTheRadiusStaysUnassociated) {
  auto tracks = ThreeMasterTracks();
  tracks.push_back({300, {101.0, 100.0}, {1.0, 0.0}, 1});   // right next to A, other cluster
  tracks.push_back({301, {170.0, 100.0}, {1.0, 0.0}, 0});   // 30 px from C > 17 px radius
  tracks.push_back({302, {102.0, 100.0}, {1.0, 0.0}, -1});  // in no cluster
  manager_.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager_.MasterOfTrack(300), -1);
  EXPECT_EQ(manager_.MasterOfTrack(301), -1);
  EXPECT_EQ(manager_.MasterOfTrack(302), -1);
}

TEST_F(AssociationTest, FullMasterTakesNoMoreVectors) {
  options_.max_vectors_per_master = 3;
  StackManager manager(options_);
  auto tracks = ThreeMasterTracks();
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 10, 10)}, f0);
  tracks.push_back({400, {101.0, 100.0}, {1.0, 0.0}, 0});
  manager.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager.MasterOfTrack(400), -1);
  EXPECT_EQ(TracksOf(manager, manager.MasterOfTrack(1)).size(), 3u);
}

TEST_F(AssociationTest, LostVectorsLeaveAndAnEmptyMasterIsDeleted) {
  auto tracks = ThreeMasterTracks();
  tracks.erase(tracks.begin(), tracks.begin() + 3);  // A's vectors all lost
  tracks.erase(tracks.begin());                      // one of B's lost
  manager_.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager_.FindMaster(a_), nullptr);
  EXPECT_EQ(TracksOf(manager_, b_), (std::set<int64_t>{12, 13}));
  EXPECT_EQ(manager_.MasterOfTrack(1), -1);
  EXPECT_EQ(manager_.masters().size(), 2u);
  EXPECT_EQ(manager_.tracked_links(), 5u);
}

// ---------------------------------------------------- detection initialisation

TEST(DetectionInitTest, ExistingMasterIsKeptAndANewDetectionTakesItsVectors) {
  // Fig. 5: one master started on a merged detection of two cars; later the
  // cars are detected separately. The box holding the old master starts
  // nothing; the other takes the vectors inside it.
  StackingOptions options = SmallOptions();
  StackManager manager(options);
  const cv::Point2d v(0.0, -1.0);
  std::vector<Track> tracks;
  for (int i = 0; i < 4; ++i) tracks.push_back({1 + i, {100.0 + i, 100.0}, v, 0});   // car 1
  for (int i = 0; i < 4; ++i) tracks.push_back({11 + i, {100.0 + i, 112.0}, v, 0});  // car 2
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(98, 96, 8, 20)}, f0);  // merged
  ASSERT_EQ(manager.masters().size(), 1u);
  const int old_id = manager.masters()[0].id;
  EXPECT_EQ(TracksOf(manager, old_id).size(), 8u);
  const cv::Point2d old_position = manager.masters()[0].position;  // (102, 106)
  // Car 1's box (y 96..104) does not hold the master at y=106; car 2's box
  // (y 104..116) does.
  manager.InitializeFromDetections({MakeDetection(98, 96, 8, 8), MakeDetection(98, 104, 8, 12)},
                                   f0);
  ASSERT_EQ(manager.masters().size(), 2u);
  EXPECT_EQ(manager.masters()[0].id, old_id);
  EXPECT_EQ(manager.masters()[0].position, old_position);  // not re-initialised
  EXPECT_EQ(TracksOf(manager, old_id), (std::set<int64_t>{11, 12, 13, 14}));
  const int new_id = manager.masters()[1].id;
  EXPECT_EQ(TracksOf(manager, new_id), (std::set<int64_t>{1, 2, 3, 4}));
  EXPECT_NEAR(manager.masters()[1].position.y, 100.0, 1e-9);
  EXPECT_NEAR(manager.masters()[1].direction_rad, -M_PI / 2, 1e-9);
  // Each vector has exactly one master.
  for (const Track& t : tracks) {
    const int m = manager.MasterOfTrack(t.id);
    EXPECT_EQ(TracksOf(manager, m).count(t.id), 1u);
    EXPECT_EQ(TracksOf(manager, m == old_id ? new_id : old_id).count(t.id), 0u);
  }
}

TEST(DetectionInitTest, ABoxHoldingMostOfAMastersVectorsStartsNoSecondMaster) {
  // A master whose position lies off its vehicle's box (it lags behind): the
  // box holds all of its vectors, so it is that master's vehicle, and only
  // the paper's rule alone (share 1) starts a new master there.
  for (double share : {0.75, 1.0}) {
    StackingOptions options = SmallOptions();
    options.init_max_master_share = share;
    StackManager manager(options);
    std::vector<Track> tracks;
    for (int i = 0; i < 4; ++i) tracks.push_back({1 + i, {100.0 + i, 100.0}, {0.0, -1.0}, 0});
    MotionFrame f0 = MakeFrame(0, tracks);
    manager.Update(kGray, f0);
    manager.InitializeFromDetections({MakeDetection(98, 96, 8, 20)}, f0);  // centre y = 106
    ASSERT_EQ(manager.masters().size(), 1u);
    const int old_id = manager.masters()[0].id;
    manager.InitializeFromDetections({MakeDetection(98, 96, 8, 8)}, f0);  // y 96..104
    // With share 1 the new master takes all four vectors and the old one,
    // left with none, is deleted.
    ASSERT_EQ(manager.masters().size(), 1u);
    EXPECT_EQ(manager.masters()[0].id == old_id, share < 1) << "share " << share;
    EXPECT_EQ(TracksOf(manager, manager.masters()[0].id).size(), 4u);
  }
}

TEST(DetectionInitTest, TooFewVectorsStartNothing) {
  StackManager manager(SmallOptions());
  std::vector<Track> tracks = {{1, {100, 100}, {1, 0}, 0}, {2, {101, 100}, {1, 0}, 0}};
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 10, 10)}, f0);
  EXPECT_TRUE(manager.masters().empty());
}

TEST(DetectionInitTest, CapsAtTheVectorsClosestToTheCentre) {
  StackingOptions options = SmallOptions();
  options.max_vectors_per_master = 4;
  StackManager manager(options);
  std::vector<Track> tracks;
  for (int i = 0; i < 8; ++i) tracks.push_back({i, {100.0 + 2 * i, 100.0}, {1, 0}, 0});
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(99, 95, 16, 10)}, f0);  // centre x = 107
  ASSERT_EQ(manager.masters().size(), 1u);
  EXPECT_EQ(TracksOf(manager, manager.masters()[0].id), (std::set<int64_t>{2, 3, 4, 5}));
}

// ------------------------------------------------------------ k-means init

TEST(KMeansInitTest, TwoQueuedVehiclesInOneClusterGetOneMasterEach) {
  StackingOptions options = SmallOptions();
  options.init = StackInit::kKMeans;
  StackManager manager(options);
  std::vector<Track> tracks;
  // Two cars driving along +x, 30 px apart (k = round(~36 / 17) = 2).
  for (int i = 0; i < 6; ++i) {
    tracks.push_back({1 + i, {100.0 + (i % 3) * 3, 100.0 + (i / 3) * 3}, {1.0, 0.0}, 0});
    tracks.push_back({11 + i, {130.0 + (i % 3) * 3, 100.0 + (i / 3) * 3}, {1.1, 0.0}, 0});
  }
  manager.Update(kGray, MakeFrame(0, tracks));
  ASSERT_EQ(manager.masters().size(), 2u);
  EXPECT_EQ(TracksOf(manager, manager.MasterOfTrack(1)), (std::set<int64_t>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(TracksOf(manager, manager.MasterOfTrack(11)),
            (std::set<int64_t>{11, 12, 13, 14, 15, 16}));
  EXPECT_NEAR(manager.FindMaster(manager.MasterOfTrack(11))->position.x, 133.0, 1e-9);
  EXPECT_TRUE(manager.masters()[0].layer_added);  // a stack starts with its master
  // Detections do not start masters in k-means mode, and a cluster that
  // has a master is not clustered again.
  manager.InitializeFromDetections({MakeDetection(150, 90, 20, 20)}, MakeFrame(0, tracks));
  manager.Update(kGray, MakeFrame(1, tracks));
  EXPECT_EQ(manager.masters().size(), 2u);
}

// ------------------------------------------------------------ pose update

// A rigid vehicle: vectors at fixed body offsets; the pose moves by a known
// rotation and translation. Suggestions are noisy and 4 of 21 vectors are
// gross outliers; the master must follow the known motion.
class PoseTest : public ::testing::TestWithParam<bool> {};

TEST_P(PoseTest, RecoversAKnownRigidMotionFromNoisySuggestionsWithOutliers) {
  StackingOptions options = SmallOptions();
  options.use_master_direction = GetParam();
  StackManager manager(options);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.15);
  std::uniform_real_distribution<double> body_u(-3.0, 3.0), body_v(-7.0, 7.0);
  std::vector<cv::Point2d> body;  // (across, along) offsets from the vehicle centre
  for (int i = 0; i < 21; ++i) body.push_back({body_u(rng), body_v(rng)});
  const double speed = 1.2;
  auto tracks_at = [&](cv::Point2d centre, double heading, bool outliers) {
    const cv::Point2d d(std::cos(heading), std::sin(heading)), right(-d.y, d.x);
    std::vector<Track> t;
    for (int i = 0; i < 21; ++i) {
      cv::Point2d p = centre + body[i].x * right + body[i].y * d;
      cv::Point2d vel = speed * d;
      if (outliers && i % 5 == 0) {
        p += cv::Point2d(9.0, -6.0);  // a feature slipped to the background
        vel = {-0.5, 0.7};
      } else {
        p += cv::Point2d(noise(rng), noise(rng));
        vel += 0.05 * cv::Point2d(noise(rng), noise(rng));
      }
      t.push_back({i, p, vel, 0});
    }
    return t;
  };
  const cv::Point2d c0(150.0, 100.0);
  const double h0 = 0.3;
  MotionFrame f0 = MakeFrame(0, tracks_at(c0, h0, false));
  manager.Update(kGray, f0);
  // Off-centre box, so that the master is not at the rotation centre.
  manager.InitializeFromDetections({MakeDetection(c0.x - 8.5, c0.y - 11, 20, 20)}, f0);
  ASSERT_EQ(manager.masters().size(), 1u);
  ASSERT_EQ(manager.masters()[0].track_ids.size(), 21u);
  const int id = manager.masters()[0].id;
  const cv::Point2d master0 = manager.masters()[0].position;  // the box centre
  const double theta0 = manager.masters()[0].direction_rad;
  // Move: rotate by phi about c0 and translate.
  for (double phi : {0.05, 0.12, 0.2}) {
    const cv::Point2d t(6.0, 3.5);
    const cv::Point2d c1 = c0 + t;
    manager.Update(kGray, MakeFrame(1, tracks_at(c1, h0 + phi, true)));
    const MasterInfo* m = manager.FindMaster(id);
    ASSERT_NE(m, nullptr);
    const cv::Point2d r = master0 - c0;
    const cv::Point2d expected = c1 + cv::Point2d(std::cos(phi) * r.x - std::sin(phi) * r.y,
                                                  std::sin(phi) * r.x + std::cos(phi) * r.y);
    EXPECT_NEAR(m->position.x, expected.x, 0.25) << "phi " << phi;
    EXPECT_NEAR(m->position.y, expected.y, 0.25) << "phi " << phi;
    EXPECT_NEAR(WrapAngle(m->direction_rad - (theta0 + phi)), 0.0, 0.03) << "phi " << phi;
    EXPECT_NEAR(m->velocity.x, speed * std::cos(h0 + phi), 0.05);
    EXPECT_TRUE(m->layer_added);
    // Suggestions of frame 1 only: go back to the initial pose for the next phi.
    manager.Update(kGray, MakeFrame(0, tracks_at(c0, h0, false)));
  }
}

INSTANTIATE_TEST_SUITE_P(DirectionSource, PoseTest, ::testing::Bool());

TEST(PoseGateTest, DisagreeingSuggestionsSkipTheLayer) {
  StackManager manager(SmallOptions());
  std::vector<Track> tracks;
  for (int i = 0; i < 6; ++i) tracks.push_back({i, {100.0 + i, 100.0}, {1, 0}, 0});
  MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 12, 10)}, f0);
  manager.Update(kGray, f0);
  ASSERT_TRUE(manager.masters()[0].layer_added);
  EXPECT_EQ(manager.masters()[0].stack_height, 1);
  // The vectors scatter: each moves by a different amount (> 1.5 px MAD).
  for (int i = 0; i < 6; ++i) tracks[i].position.x += 4.0 * i;
  manager.Update(kGray, MakeFrame(1, tracks));
  EXPECT_FALSE(manager.masters()[0].layer_added);
  EXPECT_EQ(manager.masters()[0].stack_height, 1);
  // An unregistered frame adds no layer either.
  MotionFrame unregistered = f0;
  unregistered.registered = false;
  StackManager other(SmallOptions());
  other.Update(kGray, f0);
  other.InitializeFromDetections({MakeDetection(95, 95, 12, 10)}, f0);
  other.Update(kGray, unregistered);
  EXPECT_FALSE(other.masters()[0].layer_added);
}

// A master started on a merged box of two cars side by side in one cluster:
// 5 vectors on car 1 (y = 100) and 3 on car 2 (y = 108). Car 2 is slower by
// `lag` px per frame along x. Returns the master id.
int StartMergedMaster(StackManager* manager, std::vector<Track>* tracks) {
  for (int i = 0; i < 5; ++i) tracks->push_back({1 + i, {100.0 + 2 * i, 100.0}, {2, 0}, 0});
  for (int i = 0; i < 3; ++i) tracks->push_back({11 + i, {100.0 + 2 * i, 108.0}, {2, 0}, 0});
  const MotionFrame f0 = MakeFrame(0, *tracks);
  manager->Update(kGray, f0);
  manager->InitializeFromDetections({MakeDetection(95, 95, 20, 18)}, f0);
  return manager->masters().at(0).id;
}

void MoveCars(std::vector<Track>* tracks, double lag) {
  for (Track& t : *tracks) t.position.x += t.id < 10 ? 2.0 : 2.0 - lag;
}

TEST(PoseReleaseTest, ADriftingMinorityIsReleasedAndTheMasterFollowsTheRest) {
  StackingOptions options = SmallOptions();
  options.release_distance_px = 2;
  StackManager manager(options);
  std::vector<Track> tracks;
  const int id = StartMergedMaster(&manager, &tracks);
  const cv::Point2d start = manager.FindMaster(id)->position;
  ASSERT_EQ(TracksOf(manager, id).size(), 8u);
  // Car 2 lags 0.5 px per frame: its suggestions leave the 2 px limit
  // after the 5th frame, and the master keeps car 1's offset.
  for (int frame = 1; frame <= 8; ++frame) {
    MoveCars(&tracks, 0.5);
    manager.Update(kGray, MakeFrame(frame, tracks));
    const MasterInfo* m = manager.FindMaster(id);
    ASSERT_NE(m, nullptr);
    EXPECT_TRUE(m->layer_added) << "frame " << frame;
    const bool released = 0.5 * frame > 2.0;
    EXPECT_EQ(m->track_ids.size(), released ? 5u : 8u) << "frame " << frame;
    if (released) {
      EXPECT_NEAR(m->position.x, start.x + 2.0 * frame, 1e-9);
      EXPECT_NEAR(m->position.y, start.y, 1e-9);
      for (int64_t t : {11, 12, 13}) EXPECT_EQ(manager.MasterOfTrack(t), -1);
    }
  }
  // Car 2's vectors neighbour car 1's (within knn_radius_px) but do not
  // join the master that released them again; a box on car 2 alone, which
  // does not hold the master, starts a master for them.
  manager.Update(kGray, MakeFrame(9, tracks));
  for (int64_t t : {11, 12, 13}) EXPECT_EQ(manager.MasterOfTrack(t), -1);
  const MotionFrame last = MakeFrame(9, tracks);
  const cv::Point2d car2 = tracks[5].position;
  manager.InitializeFromDetections({MakeDetection(car2.x - 2, 105, 10, 6)}, last);
  ASSERT_EQ(manager.masters().size(), 2u);
  EXPECT_EQ(TracksOf(manager, manager.masters()[1].id), (std::set<int64_t>{11, 12, 13}));
}

// Without release a master's mixed vectors stay until the tracker loses
// enough of the majority's: at an even split the median sits between the
// cars and the gate skips every layer from then on. With release the
// drifting minority left before that, and the master keeps stacking car 1.
class PoseReleaseLossTest : public ::testing::TestWithParam<bool> {};

TEST_P(PoseReleaseLossTest, LosingTheMajoritysTracksStopsTheStackOnlyWithoutRelease) {
  const bool release = GetParam();
  StackingOptions options = SmallOptions();
  options.release_distance_px = release ? 2 : 0;
  StackManager manager(options);
  std::vector<Track> tracks;
  const int id = StartMergedMaster(&manager, &tracks);
  for (int frame = 1; frame <= 10; ++frame) {
    MoveCars(&tracks, 1.0);          // car 2 is 1 px behind per frame
    if (frame == 4 || frame == 5) {  // the tracker loses car 1's tracks 5, then 4
      const int64_t lost = frame == 4 ? 5 : 4;
      std::erase_if(tracks, [&](const Track& t) { return t.id == lost; });
    }
    manager.Update(kGray, MakeFrame(frame, tracks));
    const MasterInfo* m = manager.FindMaster(id);
    ASSERT_NE(m, nullptr);
    // Without release: 3 of car 1 against 3 of car 2 from frame 5, and the
    // MAD, half their distance (2.5 px and more), exceeds 1.5 px.
    EXPECT_EQ(m->layer_added, release || frame < 5) << "frame " << frame;
  }
  EXPECT_EQ(TracksOf(manager, id),
            release ? (std::set<int64_t>{1, 2, 3}) : (std::set<int64_t>{1, 2, 3, 11, 12, 13}));
}

INSTANTIATE_TEST_SUITE_P(ReleaseOnOff, PoseReleaseLossTest, ::testing::Bool());

TEST(PoseReleaseTest, AnEvenSplitReleasesNothing) {
  // Four and four: neither group is a minority, so the gate decides.
  StackingOptions options = SmallOptions();
  options.release_distance_px = 2;
  StackManager manager(options);
  std::vector<Track> tracks;
  for (int i = 0; i < 4; ++i) tracks.push_back({1 + i, {100.0 + 2 * i, 100.0}, {2, 0}, 0});
  for (int i = 0; i < 4; ++i) tracks.push_back({11 + i, {100.0 + 2 * i, 108.0}, {2, 0}, 0});
  const MotionFrame f0 = MakeFrame(0, tracks);
  manager.Update(kGray, f0);
  manager.InitializeFromDetections({MakeDetection(95, 95, 20, 18)}, f0);
  const int id = manager.masters().at(0).id;
  for (int frame = 1; frame <= 10; ++frame) {
    MoveCars(&tracks, 0.5);
    manager.Update(kGray, MakeFrame(frame, tracks));
  }
  EXPECT_EQ(TracksOf(manager, id).size(), 8u);
  EXPECT_FALSE(manager.FindMaster(id)->layer_added);
}

// ------------------------------------------------------------ suitability

class SuitabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.area_width_px = 100;
    options_.area_length_px = 300;
    options_.h_min = 25;
    master_.position = {200, 150};
    master_.direction_rad = 0.5;
    master_.velocity = {1.2 * std::cos(0.5), 1.2 * std::sin(0.5)};
    master_.stack_height = 30;
    master_.layer_added = true;
    cluster_.velocity = master_.velocity;
    cluster_.direction_rad = 0.5;
    cluster_.box = {190, 140, 20, 20};
    cluster_.roi.center = {200, 150};
    cluster_.roi.length = 40;
    cluster_.roi.width = 16;
    cluster_.roi.angle_rad = 0.5;
  }
  StackingOptions options_;
  MasterInfo master_;
  MotionCluster cluster_;
};

TEST_F(SuitabilityTest, AllFourCriteriaHold) {
  EXPECT_EQ(CheckSuitability(options_, master_, cluster_), Suitability::kSuitable);
}

TEST_F(SuitabilityTest, EachViolatedCriterionAloneMakesItUnsuitable) {
  {
    MasterInfo m = master_;
    m.velocity *= 1.6;  // 0.72 px/frame faster, same direction
    EXPECT_EQ(CheckSuitability(options_, m, cluster_), Suitability::kVelocity);
  }
  {
    // Same velocity, but the master's angle is 25 deg off.
    MasterInfo m = master_;
    m.direction_rad = 0.5 + 25 * M_PI / 180;
    EXPECT_EQ(CheckSuitability(options_, m, cluster_), Suitability::kDirection);
  }
  {
    MotionCluster c = cluster_;
    c.roi.length = 320;  // longer than the 300 px stack area
    EXPECT_EQ(CheckSuitability(options_, master_, c), Suitability::kClusterOutside);
    c = cluster_;
    c.roi.center += cv::Point2d(-std::sin(0.5), std::cos(0.5)) * 45.0;  // sideways out of 100
    c.box = {c.roi.center.x - 10, c.roi.center.y - 10, 20, 20};
    c.box.x -= 40;  // keep the master inside the box
    c.box.w += 80;
    c.box.y -= 40;
    c.box.h += 80;
    EXPECT_EQ(CheckSuitability(options_, master_, c), Suitability::kClusterOutside);
  }
  {
    MotionCluster c = cluster_;
    c.box = {211, 140, 20, 20};  // master at x=200 not inside
    EXPECT_EQ(CheckSuitability(options_, master_, c), Suitability::kMasterOutside);
  }
  {
    MasterInfo m = master_;
    m.stack_height = 25;  // must exceed h_min
    EXPECT_EQ(CheckSuitability(options_, m, cluster_), Suitability::kTooLow);
    m.stack_height = 26;
    EXPECT_EQ(CheckSuitability(options_, m, cluster_), Suitability::kSuitable);
  }
  {
    MasterInfo m = master_;
    m.layer_added = false;
    EXPECT_EQ(CheckSuitability(options_, m, cluster_), Suitability::kNoLayerThisFrame);
  }
}

// ------------------------------------------- synthetic sequence (stacking)

// Textured background, a textured vehicle (16 x 32 px, motion up in its own
// frame) driving at 1.4 px/frame along -60 deg over it with a static camera.
// The motion vectors are body points of the vehicle, from the known motion.
struct Scene {
  cv::Mat background;
  cv::Mat vehicle;  // upright texture, CV_32F, 16 x 32
  double heading = -M_PI / 3;
  double speed = 1.4;
  cv::Point2d start{110.0, 170.0};
  std::vector<cv::Point2d> body;  // (across, along) offsets

  explicit Scene(unsigned seed) {
    std::mt19937 rng(seed);
    cv::Mat noise(240, 320, CV_32F);
    cv::randn(noise, 0, 1);
    cv::GaussianBlur(noise, noise, cv::Size(0, 0), 1.0);
    cv::Scalar mean, stddev;
    cv::meanStdDev(noise, mean, stddev);
    noise.convertTo(background, CV_8U, 45.0 / stddev[0], 110.0);
    vehicle.create(32, 16, CV_32F);
    for (int v = 0; v < 32; ++v) {
      for (int u = 0; u < 16; ++u) {
        // Windscreen band, roof and dark sides: structure at several scales.
        double g = 200;
        if (v >= 6 && v < 10) g = 40;
        if (u < 2 || u >= 14) g = 90;
        if ((u / 4 + v / 4) % 2 == 0 && v >= 12) g -= 50;
        vehicle.at<float>(v, u) = static_cast<float>(g);
      }
    }
    // Soft edges, so that resampling the rendered frame reproduces it.
    cv::GaussianBlur(vehicle, vehicle, cv::Size(0, 0), 0.8, 0.8, cv::BORDER_REPLICATE);
    std::uniform_real_distribution<double> bu(-6.0, 6.0), bv(-14.0, 14.0);
    for (int i = 0; i < 15; ++i) body.push_back({bu(rng), bv(rng)});
  }

  cv::Point2d Centre(int t) const {
    return start + speed * t * cv::Point2d(std::cos(heading), std::sin(heading));
  }

  // Vehicle texture at upright coordinates (u, v) in [0,16) x [0,32),
  // bilinear, or -1 outside.
  double VehicleAt(double u, double v) const {
    const double x = u - 0.5, y = v - 0.5;
    if (x < 0 || y < 0 || x > 15 || y > 31) return -1;
    const int x0 = std::min(14, static_cast<int>(x)), y0 = std::min(30, static_cast<int>(y));
    const double fx = x - x0, fy = y - y0;
    const auto& T = vehicle;
    return (1 - fy) * ((1 - fx) * T.at<float>(y0, x0) + fx * T.at<float>(y0, x0 + 1)) +
           fy * ((1 - fx) * T.at<float>(y0 + 1, x0) + fx * T.at<float>(y0 + 1, x0 + 1));
  }

  cv::Mat Frame(int t) const {
    cv::Mat f = background.clone();
    const cv::Point2d c = Centre(t);
    const cv::Point2d d(std::cos(heading), std::sin(heading)), right(-d.y, d.x);
    for (int y = 0; y < f.rows; ++y) {
      for (int x = 0; x < f.cols; ++x) {
        const cv::Point2d q = cv::Point2d(x + 0.5, y + 0.5) - c;
        const double g = VehicleAt(8.0 + q.dot(right), 16.0 - q.dot(d));
        if (g >= 0) f.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(g);
      }
    }
    return f;
  }

  MotionFrame Motion(int t, std::mt19937* rng) const {
    std::normal_distribution<double> noise(0.0, 0.05);
    const cv::Point2d d(std::cos(heading), std::sin(heading)), right(-d.y, d.x);
    std::vector<Track> tracks;
    for (size_t i = 0; i < body.size(); ++i) {
      const cv::Point2d p = Centre(t) + body[i].x * right + body[i].y * d;
      tracks.push_back({static_cast<int64_t>(i), p + cv::Point2d(noise(*rng), noise(*rng)),
                        speed * d + cv::Point2d(noise(*rng), noise(*rng)), 0});
    }
    return MakeFrame(t, tracks, 6.0, 3.0);
  }
};

class SyntheticStackingTest : public ::testing::TestWithParam<StackArrangement> {};

TEST_P(SyntheticStackingTest, BackgroundBlursWhileTheVehicleStaysSharp) {
  const Scene scene(11);
  StackingOptions options;  // paper defaults: 100 x 300, H = 50, H_min = 25
  options.arrangement = GetParam();
  StackManager manager(options);
  std::mt19937 rng(21);
  const int frames = 45;
  cv::Mat first_layer;
  std::vector<SearchPatch> patches;
  for (int t = 0; t < frames; ++t) {
    const cv::Mat frame = scene.Frame(t);
    const MotionFrame motion = scene.Motion(t, &rng);
    manager.Update(frame, motion);
    manager.SuitablePatches(motion, 0, &patches);
    if (t <= 25) {
      EXPECT_TRUE(patches.empty()) << "t " << t;  // height <= 25 so far
    } else {
      EXPECT_EQ(patches.size(), 1u) << "t " << t;
    }
    if (t == 0) {
      const cv::Point2d c = scene.Centre(0);
      manager.InitializeFromDetections({MakeDetection(c.x - 10, c.y - 16, 20, 32)}, motion);
      ASSERT_EQ(manager.masters().size(), 1u);
    }
    if (t == 1) first_layer = manager.StackedImage(manager.masters()[0].id).clone();
  }
  ASSERT_EQ(patches.size(), 1u);
  const SearchPatch& patch = patches[0];
  const MasterInfo& master = manager.masters()[0];
  EXPECT_EQ(patch.source, "stack");
  EXPECT_EQ(patch.stack_id, master.id);
  EXPECT_EQ(patch.cluster, 0);
  EXPECT_EQ(master.stack_height, frames - 1);
  EXPECT_LT(cv::norm(master.position - scene.Centre(frames - 1)), 0.3);
  // Per-frame direction noise: median of 15 velocities with 0.05 px/frame
  // noise at 1.4 px/frame, sigma ~0.012 rad.
  EXPECT_NEAR(WrapAngle(master.direction_rad - scene.heading), 0.0, 0.04);
  // The patch maps to the vehicle in the image.
  const cv::Point2d mapped = Apply(patch.image_from_patch, {50.0, 150.0});
  EXPECT_LT(cv::norm(mapped - scene.Centre(frames - 1)), 0.3);

  // Vehicle region (stack px 42..58 x 134..166 is the 16 x 32 vehicle at the
  // centre): compare with the known texture, 1 px inside its border.
  auto vehicle_error = [&](const cv::Mat& img, int du) {
    double error = 0;
    int pixels = 0;
    for (int v = 135; v < 165; ++v) {
      for (int u = 43; u < 57; ++u) {
        const double expected = scene.VehicleAt(u - 42 + 0.5, v - 134 + 0.5);
        error += std::abs(img.at<uint8_t>(v, u + du) - expected);
        ++pixels;
      }
    }
    return error / pixels;
  };
  // Resampling the rendered frame costs ~5 grey values in one layer; the
  // stack must be at least as close, and far closer than a 1 px misalignment.
  const double single_error = vehicle_error(first_layer, 0);
  const double stacked_error = vehicle_error(patch.image, 0);
  EXPECT_LT(stacked_error, 6.0) << ToString(GetParam());
  EXPECT_LT(stacked_error, single_error + 1.0) << ToString(GetParam());
  EXPECT_GT(vehicle_error(patch.image, 1), 2.5 * stacked_error) << ToString(GetParam());

  // Background ring around the vehicle, inside the frame in every layer:
  // variance of the stacked image against a single layer.
  auto background_variance = [&](const cv::Mat& img) {
    double s = 0, s2 = 0;
    int n = 0;
    for (int v = 110; v < 190; ++v) {
      for (int u = 20; u < 80; ++u) {
        if (u >= 38 && u < 62 && v >= 128 && v < 172) continue;  // vehicle + margin
        const double g = img.at<uint8_t>(v, u);
        s += g;
        s2 += g * g;
        ++n;
      }
    }
    return s2 / n - (s / n) * (s / n);
  };
  const double single = background_variance(first_layer);
  const double stacked = background_variance(patch.image);
  EXPECT_GT(single, 1000.0);  // the texture is there (std 45)
  EXPECT_LT(stacked, 0.2 * single)
      << ToString(GetParam()) << " single " << single << " stacked " << stacked;
  // Valid where the stack area was inside the frame (all of the checked
  // region), invalid far outside (the 300 px stack area leaves the frame).
  EXPECT_EQ(patch.valid.at<uint8_t>(150, 50), 255);
  EXPECT_EQ(patch.valid.at<uint8_t>(299, 50), 0);  // 150 px behind: below the frame
  EXPECT_EQ(patch.image.at<uint8_t>(299, 50), kOutsideFill);
}

INSTANTIATE_TEST_SUITE_P(Arrangements, SyntheticStackingTest,
                         ::testing::Values(StackArrangement::kAccumulation,
                                           StackArrangement::kCircularMean,
                                           StackArrangement::kCircularMedian));

TEST(RenderStackViewTest, DrawsBothPanelsWithTheMastersColour) {
  const Scene scene(3);
  StackManager manager(StackingOptions{});
  std::mt19937 rng(2);
  MotionFrame motion = scene.Motion(0, &rng);
  manager.Update(scene.Frame(0), motion);
  const cv::Point2d c = scene.Centre(0);
  manager.InitializeFromDetections({MakeDetection(c.x - 10, c.y - 16, 20, 32)}, motion);
  const int id = manager.masters()[0].id;
  cv::Mat view;
  EXPECT_FALSE(RenderStackView(scene.Frame(0), motion, id, 2, &manager, &view));  // no layer yet
  motion = scene.Motion(1, &rng);
  manager.Update(scene.Frame(1), motion);
  ASSERT_TRUE(RenderStackView(scene.Frame(1), motion, id, 2, &manager, &view));
  EXPECT_EQ(view.type(), CV_8UC3);
  EXPECT_EQ(view.rows, 600);
  EXPECT_EQ(view.cols, 2 * 200 + 4);
  const cv::Scalar colour = MasterColor(id);
  const cv::Vec3b expected(static_cast<uint8_t>(colour[0]), static_cast<uint8_t>(colour[1]),
                           static_cast<uint8_t>(colour[2]));
  // The master cross at the centre of each panel.
  EXPECT_EQ(view.at<cv::Vec3b>(300, 100), expected);
  EXPECT_EQ(view.at<cv::Vec3b>(300, 204 + 100), expected);
  EXPECT_FALSE(RenderStackView(scene.Frame(1), motion, id + 99, 2, &manager, &view));
}

// ------------------------------------------------------------------ memory

// Vehicles appear, drive and vanish for thousands of frames; masters, links
// and stack memory stay bounded and drop back once the road is empty.
TEST(StackMemoryTest, StateStaysFlatOverALongSequenceWithChurn) {
  StackingOptions options = SmallOptions();
  StackManager manager(options);
  const size_t per_stack =
      ImageStack(options.arrangement, options.AreaWidthPx(), options.AreaLengthPx(), options.height)
          .memory_bytes() +
      4 * static_cast<size_t>(options.AreaWidthPx() * options.AreaLengthPx());
  const cv::Mat gray(120, 400, CV_8UC1, cv::Scalar(80));
  int64_t next_track = 0;
  struct Car {
    cv::Point2d position;
    std::vector<int64_t> ids;
    std::vector<cv::Point2d> offsets;
  };
  std::vector<Car> cars;
  std::mt19937 rng(1);
  const size_t pool_cap = std::max<size_t>(8, static_cast<size_t>(options.preallocated_stacks));
  size_t peak_masters = 0, bytes_at_1000 = 0;
  const int frames = 6000;
  for (int t = 0; t < frames; ++t) {
    if (t < frames - 250 && t % 7 == 0) {
      Car car;
      car.position = {0.0, 30.0 + 20.0 * static_cast<double>(rng() % 4)};
      for (int i = 0; i < 6; ++i) {
        car.ids.push_back(next_track++);
        car.offsets.push_back({-4.0 + 2.0 * (i % 3), -2.0 + 4.0 * (i / 3)});
      }
      cars.push_back(car);
    }
    for (Car& car : cars) {
      car.position.x += 2.0;
      if (t % 13 == 0) car.ids[t % car.ids.size()] = next_track++;  // a feature is replaced
    }
    cars.erase(std::remove_if(cars.begin(), cars.end(),
                              [](const Car& car) { return car.position.x > 400; }),
               cars.end());
    std::vector<Track> tracks;
    std::vector<Detection> detections;
    for (size_t c = 0; c < cars.size(); ++c) {
      for (size_t i = 0; i < cars[c].ids.size(); ++i) {
        tracks.push_back({cars[c].ids[i],
                          cars[c].position + cars[c].offsets[i],
                          {2.0, 0.0},
                          static_cast<int>(c)});
      }
      detections.push_back(MakeDetection(cars[c].position.x - 6, cars[c].position.y - 4, 12, 8));
    }
    const MotionFrame motion = MakeFrame(t, tracks);
    manager.Update(gray, motion);
    manager.InitializeFromDetections(detections, motion);
    ASSERT_LE(manager.tracked_links(), tracks.size());
    ASSERT_LE(manager.memory_bytes(),
              (manager.masters().size() + pool_cap) * per_stack + 64 * manager.tracked_links())
        << "t " << t;
    peak_masters = std::max(peak_masters, manager.masters().size());
    if (t == 1000) bytes_at_1000 = manager.memory_bytes();
    if (t == frames - 300) {
      // Same traffic as at t = 1000: same memory within a few stacks.
      EXPECT_LE(manager.memory_bytes(), bytes_at_1000 + 4 * per_stack);
    }
  }
  EXPECT_LE(peak_masters, 40u);  // ~29 cars on the road at a time, one master each
  EXPECT_GE(peak_masters, 20u);
  EXPECT_EQ(manager.masters().size(), 0u);
  EXPECT_EQ(manager.tracked_links(), 0u);
  EXPECT_LE(manager.memory_bytes(), pool_cap * per_stack);  // only the pool of freed stacks
}

// Stacks are allocated before the first frame, serve new masters, and are
// kept (not freed and allocated again) across a restart.
TEST(StackMemoryTest, PreallocatedStacksServeMastersAndSurviveAReset) {
  StackingOptions options = SmallOptions();
  options.preallocated_stacks = 3;
  const size_t stack_bytes =
      ImageStack(options.arrangement, options.AreaWidthPx(), options.AreaLengthPx(), options.height)
          .memory_bytes();
  StackManager manager(options);
  EXPECT_EQ(manager.memory_bytes(), 3 * stack_bytes);
  const MotionFrame f0 = MakeFrame(0, ThreeMasterTracks());
  const std::vector<Detection> three = {MakeDetection(95, 95, 10, 10), MakeDetection(115, 95, 10, 10),
                                        MakeDetection(135, 95, 10, 10)};
  manager.Update(kGray, f0);
  manager.InitializeFromDetections(three, f0);
  ASSERT_EQ(manager.masters().size(), 3u);
  const size_t links = manager.memory_bytes() - 3 * stack_bytes;
  EXPECT_EQ(manager.tracked_links(), 9u);
  EXPECT_GT(links, 0u);
  manager.Reset();  // as after an unregistered frame
  EXPECT_EQ(manager.masters().size(), 0u);
  EXPECT_EQ(manager.memory_bytes(), 3 * stack_bytes);  // the three stacks wait in the pool
  manager.Update(kGray, f0);
  manager.InitializeFromDetections(three, f0);
  EXPECT_EQ(manager.masters().size(), 3u);
  EXPECT_EQ(manager.memory_bytes(), 3 * stack_bytes + links);

  options.preallocated_stacks = options.max_masters + 1;
  EXPECT_THROW(options.Check(), Error);
}

}  // namespace
}  // namespace aerostack
