#include <gtest/gtest.h>

#include "io/lp_file.h"
#include "support/test_support.h"

using namespace relume;

TEST(LpFile, ParsesPlainFile) {
    auto lp = io::parseLp("2\na.jpg 0 0 1\nb.jpg 0.6 0 0.8\n", "t.lp");
    ASSERT_TRUE(lp) << lp.error().message;
    ASSERT_EQ(lp->entries.size(), 2u);
    EXPECT_EQ(lp->entries[1].baseName, "b.jpg");
    EXPECT_NEAR(lp->entries[1].light.x(), 0.6, 1e-12);
    EXPECT_TRUE(lp->notes.empty());
}

TEST(LpFile, AcceptsAndReportsQuirks) {
    // Trailing spaces on the count, a wrong count, non-unit vectors, Windows and absolute paths,
    // CRLF endings.
    auto lp = io::parseLp("3   \r\nC:\\rti\\img one.jpg 0 0 2\r\n/abs/path/b.JPG 0.5 0 0\r\n\r\nrel/c.jpg 0 0.9 0\r\nd.jpg 0 0 1\r\n",
                          "q.lp");
    ASSERT_TRUE(lp) << lp.error().message;
    ASSERT_EQ(lp->entries.size(), 4u);
    EXPECT_EQ(lp->declaredCount, 3);
    EXPECT_EQ(lp->entries[0].baseName, "img one.jpg");
    EXPECT_EQ(lp->entries[1].baseName, "b.JPG");
    EXPECT_EQ(lp->entries[2].baseName, "c.jpg");
    EXPECT_NEAR(lp->entries[0].light.norm(), 1.0, 1e-12);
    EXPECT_NEAR(lp->entries[0].lengthAsRead, 2.0, 1e-12);
    ASSERT_EQ(lp->notes.size(), 3u);
    EXPECT_NE(lp->notes[0].find("extra spaces"), std::string::npos);
    EXPECT_NE(lp->notes[1].find("says 3 lights but 4"), std::string::npos);
    EXPECT_NE(lp->notes[2].find("not unit length"), std::string::npos);
    EXPECT_NE(lp->find("B.jpg"), nullptr);  // case-insensitive fallback
    EXPECT_EQ(lp->find("zzz.jpg"), nullptr);
}

TEST(LpFile, RejectsBrokenFiles) {
    EXPECT_FALSE(io::parseLp("", "e.lp"));
    EXPECT_FALSE(io::parseLp("two\na.jpg 0 0 1\n", "e.lp"));
    auto badNumber = io::parseLp("1\na.jpg 0 x 1\n", "e.lp");
    ASSERT_FALSE(badNumber);
    EXPECT_NE(badNumber.error().message.find("line 2"), std::string::npos);
    auto zero = io::parseLp("1\na.jpg 0 0 0\n", "e.lp");
    ASSERT_FALSE(zero);
    EXPECT_NE(zero.error().message.find("zero length"), std::string::npos);
    EXPECT_FALSE(io::parseLp("1\na.jpg 0 nan 1\n", "e.lp"));
    EXPECT_FALSE(io::parseLp("2\na.jpg 0 0 1\na.jpg 0 1 0\n", "e.lp"));
}

TEST(LpFile, ReadsTheRealRtiQuirks) {
    auto item3 = io::readLp(test::dataPath("realrti/item3/dirs.lp"));
    ASSERT_TRUE(item3) << item3.error().message;
    EXPECT_EQ(item3->entries.size(), 72u);
    auto item12 = io::readLp(test::dataPath("realrti/item12/dirs.lp"));
    ASSERT_TRUE(item12) << item12.error().message;
    EXPECT_EQ(item12->declaredCount, 47);
    EXPECT_EQ(item12->entries.size(), 48u);
    auto item2 = io::readLp(test::dataPath("realrti/item2/dirs.lp"));
    ASSERT_TRUE(item2);
    bool reportedLength = false;
    for (const auto& n : item2->notes) reportedLength |= n.find("not unit length") != std::string::npos;
    EXPECT_TRUE(reportedLength);
    for (const auto& e : item2->entries) EXPECT_NEAR(e.light.norm(), 1.0, 1e-9);
}

TEST(LpFile, WriteReadRoundTrip) {
    test::TempDir dir;
    std::vector<io::LpEntry> entries = {{"a.png", "a.png", Eigen::Vector3d(0.1, 0.2, 0.9).normalized(), 1},
                                        {"b.png", "b.png", Eigen::Vector3d(-0.5, 0.1, 0.7).normalized(), 1}};
    ASSERT_TRUE(io::writeLp(dir / "x.lp", entries));
    auto back = io::readLp(dir / "x.lp");
    ASSERT_TRUE(back);
    ASSERT_EQ(back->entries.size(), 2u);
    EXPECT_LT((back->entries[1].light - entries[1].light).norm(), 1e-8);
}
