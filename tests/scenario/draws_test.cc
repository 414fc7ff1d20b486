// The trial's random streams (scenario/draws.h): one seed per stream, none equal to another's or
// to the trial seed the draws come from.
#include "scenario/draws.h"

#include <gtest/gtest.h>

#include <set>

namespace kpam2::experiment {
namespace {

TEST(Streams, EachStreamHasItsOwnSeed) {
  for (std::uint64_t trial_seed : {1ull, 2ull, 0xfeedfaceull}) {
    std::set<std::uint64_t> seeds{trial_seed};
    for (Stream s : {Stream::kPoseCamera, Stream::kPickPlacement, Stream::kPickPerception, Stream::kPadWidth,
                     Stream::kWristSensor}) {
      EXPECT_TRUE(seeds.insert(StreamSeed(trial_seed, s)).second) << "stream " << static_cast<int>(s);
    }
  }
}

TEST(Streams, TheSensorSeedIsItsStreamsAndTheDrawsDoNotDependOnIt) {
  Scenario s;
  s.instances.resize(1);
  const TrialDraws d = DrawTrial(s, 3);
  EXPECT_EQ(d.sensor_seed, StreamSeed(d.seed, Stream::kWristSensor));
  EXPECT_EQ(d.seed, TrialSeed(s.seed, 3));
}

}  // namespace
}  // namespace kpam2::experiment
