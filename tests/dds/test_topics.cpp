// The topic table is what other systems subscribe by: names unique, type names equal to
// what the generated type support registers.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "astrodeck/dds/topics.hpp"
#include "astrodeck/dds/types.hpp"

namespace astrodeck::dds {
namespace {

template <typename T>
std::string RegisteredName() {
  typename TypeSupportFor<T>::type support;
  return support.getName();
}

TEST(TopicTable, TypeNamesMatchTheGeneratedTypeSupport) {
  EXPECT_EQ(topics::kRawImage.type_name, RegisteredName<msg::RawImage>());
  EXPECT_EQ(topics::kStarObservations.type_name, RegisteredName<msg::StarObservations>());
  EXPECT_EQ(topics::kSensorAttitude.type_name, RegisteredName<msg::SensorAttitude>());
  EXPECT_EQ(topics::kInstallationCalibration.type_name,
            RegisteredName<msg::InstallationCalibration>());
  EXPECT_EQ(topics::kShipAttitude.type_name, RegisteredName<msg::ShipAttitude>());
  EXPECT_EQ(topics::kRadarMountAttitude.type_name, RegisteredName<msg::RadarMountAttitude>());
  EXPECT_EQ(topics::kShipPosition.type_name, RegisteredName<msg::ShipPosition>());
  EXPECT_EQ(topics::kWeather.type_name, RegisteredName<msg::Weather>());
  EXPECT_EQ(topics::kReferenceAttitude.type_name, RegisteredName<msg::ReferenceAttitude>());
  EXPECT_EQ(topics::kServiceStatus.type_name, RegisteredName<msg::ServiceStatus>());
  EXPECT_EQ(topics::kCalibrationCommand.type_name, RegisteredName<msg::CalibrationCommand>());
}

TEST(TopicTable, NamesAreUniqueAndNamespaced) {
  std::set<std::string> names;
  for (const TopicSpec& spec : topics::kAll) {
    EXPECT_TRUE(names.insert(spec.name).second) << spec.name;
    EXPECT_EQ(std::string(spec.name).rfind("astrodeck/", 0), 0u) << spec.name;
  }
  EXPECT_EQ(names.size(), 11u);
}

}  // namespace
}  // namespace astrodeck::dds
