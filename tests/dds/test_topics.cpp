// The topic table is what other systems subscribe by: names unique, type names equal to
// what the generated type support registers, and a registry entry for every topic.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include <iterator>
#include <vector>

#include "astrodeck/dds/topic_registry.hpp"
#include "astrodeck/dds/topics.hpp"

namespace astrodeck::dds {
namespace {

TEST(TopicRegistry, CoversEveryTopicWithItsRegisteredType) {
  const std::vector<TopicType>& registry = TopicRegistry();
  ASSERT_EQ(registry.size(), std::size(topics::kAll));
  for (std::size_t i = 0; i < registry.size(); ++i) {
    SCOPED_TRACE(topics::kAll[i].name);
    EXPECT_STREQ(registry[i].topic->name, topics::kAll[i].name);
    // What other systems subscribe by: the type name the generated type support registers.
    EXPECT_EQ(registry[i].registered_type_name(), topics::kAll[i].type_name);
    EXPECT_EQ(FindTopicType(topics::kAll[i].name), &registry[i]);
  }
  EXPECT_EQ(FindTopicType("astrodeck/no_such_topic"), nullptr);
  EXPECT_EQ(FindTopicType("ship_attitude"), nullptr);
}

TEST(TopicTable, NamesAreUniqueAndNamespaced) {
  std::set<std::string> names;
  for (const TopicSpec& spec : topics::kAll) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    EXPECT_EQ(std::string(spec.name).rfind("astrodeck/", 0), 0u) << spec.name;
  }
  EXPECT_EQ(names.size(), std::size(topics::kAll));
}

}  // namespace
}  // namespace astrodeck::dds
