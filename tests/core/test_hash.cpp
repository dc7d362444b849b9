#include "facelab/hash.h"

#include <gtest/gtest.h>

namespace facelab {

TEST(Hasher, MatchesPublishedFnv1aVectors) {
  EXPECT_EQ(Hasher().digest(), 0xcbf29ce484222325ull);
  EXPECT_EQ(Hasher().bytes("a", 1).digest(), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Hasher().bytes("foobar", 6).hex(), "85944171f73967e8");
}

TEST(Hasher, TextIsLengthPrefixed) {
  EXPECT_NE(Hasher().text("ab").text("c").digest(), Hasher().text("a").text("bc").digest());
}

}  // namespace facelab
