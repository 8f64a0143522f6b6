#include <gtest/gtest.h>

#include <random>

#include "samples/moments.h"
#include "samples/sample_cache.h"
#include "samples/sample_store.h"
#include "support/test_support.h"

using namespace relume;

namespace {
samples::PhotoSamples randomPhoto(std::size_t n, int id, double keep, unsigned seed) {
    samples::PhotoSamples p(id, n, {0, 0, 5}, {0, 0.6f, 0.8f});
    std::mt19937 rng(seed);
    std::bernoulli_distribution kept(keep);
    for (std::uint32_t v = 0; v < n; ++v)
        if (kept(rng)) p.append(v, {static_cast<std::uint16_t>(v), static_cast<std::uint16_t>(v * 3), 7});
    p.finish();
    return p;
}
}  // namespace

TEST(SampleStore, RankIndexFindsEverySample) {
    const auto p = randomPhoto(1000, 1, 0.37, 3);
    std::size_t expected = 0;
    for (std::uint32_t v = 0; v < 1000; ++v) {
        if (!p.has(v)) continue;
        EXPECT_EQ(p.indexOf(v), expected);
        EXPECT_EQ(p.rgb()[expected][0], v);
        ++expected;
    }
    EXPECT_EQ(expected, p.keptCount());
}

TEST(SampleStore, ForEachKeptCoversArbitraryRanges) {
    const auto p = randomPhoto(777, 1, 0.5, 9);
    for (auto [b, e] : {std::pair<std::size_t, std::size_t>{0, 777}, {3, 64}, {63, 65}, {64, 128}, {100, 700}, {776, 777}}) {
        std::size_t count = 0;
        samples::forEachKept(p, b, e, [&](std::uint32_t v, std::size_t i) {
            EXPECT_GE(v, b);
            EXPECT_LT(v, e);
            EXPECT_EQ(i, p.indexOf(v));
            ++count;
        });
        std::size_t expected = 0;
        for (std::size_t v = b; v < e; ++v) expected += p.has(static_cast<std::uint32_t>(v));
        EXPECT_EQ(count, expected) << b << ".." << e;
    }
}

TEST(SampleStore, MemoryIsSixBytesPerSamplePlusTheBitIndex) {
    samples::SampleStore store(100000);
    for (int i = 0; i < 5; ++i) store.add(randomPhoto(100000, i + 1, 1.0, i));
    const double perVertexPerPhoto = (static_cast<double>(store.memoryBytes()) - 6.0 * store.keptCount()) / (5 * 100000.0);
    EXPECT_LE(perVertexPerPhoto, 0.2);  // 1.5 bits + a little
    store.add(randomPhoto(100000, 3, 0.5, 1));  // replaces photo 3
    EXPECT_EQ(store.photos().size(), 5u);
    EXPECT_TRUE(store.remove(2));
    EXPECT_FALSE(store.remove(2));
}

TEST(SampleCache, RoundTripAndStaleness) {
    test::TempDir dir;
    const auto p = randomPhoto(300, 4, 0.6, 5);
    ASSERT_TRUE(samples::writeSampleCache(dir / "c" / "p.bin", p, 42));
    auto back = samples::readSampleCache(dir / "c" / "p.bin", 42, 300);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->bits(), p.bits());
    EXPECT_EQ(back->rgb(), p.rgb());
    EXPECT_EQ(back->photoId(), 4);
    EXPECT_FALSE(samples::readSampleCache(dir / "c" / "p.bin", 43, 300));   // other inputs
    EXPECT_FALSE(samples::readSampleCache(dir / "c" / "p.bin", 42, 301));   // other mesh
    const std::string bytes = test::readText(dir / "c" / "p.bin");
    test::writeText(dir / "c" / "p.bin", bytes.substr(0, bytes.size() - 5));
    EXPECT_FALSE(samples::readSampleCache(dir / "c" / "p.bin", 42, 300));   // cut short
    // One bit of one colour flipped, the size unchanged: the checksum tells.
    for (std::size_t at : {std::size_t(4), std::size_t(130), bytes.size() - 7, bytes.size() - 1}) {
        std::string flipped = bytes;
        flipped[at] ^= 0x01;
        test::writeText(dir / "c" / "p.bin", flipped);
        EXPECT_FALSE(samples::readSampleCache(dir / "c" / "p.bin", 42, 300)) << "bit flipped at byte " << at;
    }
    test::writeText(dir / "c" / "p.bin", bytes + "extra");
    EXPECT_FALSE(samples::readSampleCache(dir / "c" / "p.bin", 42, 300));   // bytes after the checksum
    test::writeText(dir / "c" / "p.bin", bytes);
    EXPECT_TRUE(samples::readSampleCache(dir / "c" / "p.bin", 42, 300));
}
