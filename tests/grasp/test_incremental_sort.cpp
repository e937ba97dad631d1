// IncrementalSort against std::stable_sort: the same sequence, read as far as needed.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

#include "incremental_sort.hpp"

using probgrasp::grasp::IncrementalSort;

namespace {

struct Item {
  double key;
  std::uint32_t index;
};

}  // namespace

TEST(IncrementalSort, ReadsTheStableSortOrderWithTiesByIndex) {
  std::mt19937 rng(11);
  for (const size_t n : {0u, 1u, 5u, 63u, 64u, 65u, 200u, 1000u, 5000u}) {
    std::vector<Item> items(n);
    for (size_t i = 0; i < n; ++i) items[i] = {double(rng() % 17) / 16.0, static_cast<std::uint32_t>(i)};  // many ties
    std::vector<Item> ref = items;
    std::stable_sort(ref.begin(), ref.end(), [](const Item& x, const Item& y) { return x.key > y.key; });
    auto less = [](const Item& x, const Item& y) { return x.key != y.key ? x.key > y.key : x.index < y.index; };
    IncrementalSort<Item, decltype(less)> lazy(items, less);
    ASSERT_EQ(lazy.size(), n);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_EQ(lazy.at(i).index, ref[i].index) << "n " << n << " position " << i;
      ASSERT_EQ(lazy.at(i).key, ref[i].key);
    }
    EXPECT_EQ(lazy.sortedPrefix(), n);
  }
}

TEST(IncrementalSort, SortsOnlyWhatIsRead) {
  std::vector<int> v(10000);
  for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<int>((i * 7919) % 10007);
  auto less = [](int a, int b) { return a < b; };
  IncrementalSort<int, decltype(less)> lazy(v, less, 64);
  EXPECT_EQ(lazy.sortedPrefix(), 0u);
  const int smallest = lazy.at(0);
  EXPECT_EQ(smallest, *std::min_element(v.begin(), v.end()));
  EXPECT_EQ(lazy.sortedPrefix(), 64u);
  lazy.at(64);  // the next slice is twice as long
  EXPECT_EQ(lazy.sortedPrefix(), 64u + 128u);
  std::vector<int> ref = v;
  std::sort(ref.begin(), ref.end());
  for (size_t i = 0; i < 500; ++i) EXPECT_EQ(lazy.at(i), ref[i]);
}
