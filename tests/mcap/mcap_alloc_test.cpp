// SPDX-License-Identifier: Apache-2.0
// Heap allocations of the MCAP writer and reader in their steady state: a
// replaced global operator new counts every one in this executable (which is
// why it is one of its own). Once the chunk and index buffers have grown,
// Write() allocates nothing between chunks and the reader nothing at all.
#include <fmt/format.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#include "mcap/mcap_reader.hpp"
#include "mcap/mcap_writer.hpp"
#include "mcap_test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace shoal::mcap;
using namespace shoal::mcap::test;

namespace {

constexpr int kChannels = 12;
constexpr int kWarmSteps = 400, kSteps = 4000;  // about 3 and 30 chunks of 64 KiB

}  // namespace

TEST_CASE("mcap alloc: Write allocates nothing between chunks, Next nothing once warm",
          "[mcap][alloc]") {
  const Compression compression = GENERATE(Compression::kZstd, Compression::kNone);
  TempFile f(compression == Compression::kZstd ? "alloc-zstd" : "alloc-none");
  std::vector<std::string> payloads;  // the sizes of a step's samples, 40..260 bytes
  for (int c = 0; c < kChannels; ++c)
    payloads.emplace_back(40 + 20 * c, static_cast<char>('a' + c));
  long between_chunks = 0, at_chunks = 0;
  std::uint64_t closed = 0;
  {
    WriterOptions options;
    options.compression = compression;
    options.chunk_size = 64 << 10;
    Writer w(f.str(), options);
    const std::uint16_t schema = w.AddSchema("s", "omgidl", "struct S {};");
    for (int c = 0; c < kChannels; ++c) w.AddChannel(schema, fmt::format("/c{}", c), "cdr");
    for (int step = 0; step < kWarmSteps + kSteps; ++step) {
      for (int c = 0; c < kChannels; ++c) {
        const std::uint64_t chunks = w.chunks();
        const long before = g_allocations.load();
        const auto t = static_cast<std::uint64_t>(step) * 10'000'000;
        w.Write(static_cast<std::uint16_t>(c), static_cast<std::uint32_t>(step), t, t,
                AsBytes(payloads[static_cast<std::size_t>(c)]));
        if (step < kWarmSteps) continue;
        const long n = g_allocations.load() - before;
        if (w.chunks() == chunks) {
          between_chunks += n;
        } else {
          at_chunks += n;
          ++closed;
        }
      }
    }
  }
  CHECK(closed > 20);
  CHECK(between_chunks == 0);
  // Closing a chunk keeps its index entry: a few allocations per chunk.
  CHECK(at_chunks <= static_cast<long>(4 * closed));

  Reader r(f.str());
  MessageView m;
  std::uint64_t read = 0;
  long reading = 0;
  for (;;) {
    const long before = g_allocations.load();
    const bool more = r.Next(m);
    if (read >= static_cast<std::uint64_t>(kWarmSteps * kChannels)) {
      reading += g_allocations.load() - before;
    }
    if (!more) break;
    ++read;
  }
  CHECK(read == static_cast<std::uint64_t>((kWarmSteps + kSteps) * kChannels));
  CHECK(reading == 0);
}
