// The generated message types (astrodeck::msg, from idl/) and the type support that
// Fast DDS needs for each, so that Writer<T> and Reader<T> need only the message type.
#pragma once

#include "commonPubSubTypes.h"
#include "sensorPubSubTypes.h"
#include "servicePubSubTypes.h"
#include "shipPubSubTypes.h"

namespace astrodeck::dds {

// The generated PubSubType with a deserialize that never throws. fastddsgen 2.x code catches
// only fastcdr's NotEnoughMemoryException: a sample with a bad encapsulation byte, or a
// boolean that is neither 0 nor 1, throws BadParamException out of Fast DDS' take() into
// the service, and the sample stays in the reader's history, so every later take() throws
// again and the reader is wedged (found by tests/fuzz, target cdr). Here any exception is a
// sample that does not parse: deserialize returns false and Fast DDS drops it.
template <typename Generated>
class SafePubSubType : public Generated {
 public:
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    try {
      return Generated::deserialize(payload, data);
    } catch (...) {
      return false;
    }
  }
};

// TypeSupportFor<T>::type is the type support of message type T: the generated PubSubType,
// made safe against malformed samples.
template <typename T>
struct TypeSupportFor;

#define ASTRODECK_DDS_TYPE_SUPPORT(Type)                 \
  template <>                                            \
  struct TypeSupportFor<msg::Type> {                     \
    using type = SafePubSubType<msg::Type##PubSubType>;  \
  }

ASTRODECK_DDS_TYPE_SUPPORT(RawImage);
ASTRODECK_DDS_TYPE_SUPPORT(StarObservations);
ASTRODECK_DDS_TYPE_SUPPORT(SensorAttitude);
ASTRODECK_DDS_TYPE_SUPPORT(InstallationCalibration);
ASTRODECK_DDS_TYPE_SUPPORT(ShipAttitude);
ASTRODECK_DDS_TYPE_SUPPORT(RadarMountAttitude);
ASTRODECK_DDS_TYPE_SUPPORT(ShipPosition);
ASTRODECK_DDS_TYPE_SUPPORT(Weather);
ASTRODECK_DDS_TYPE_SUPPORT(ReferenceAttitude);
ASTRODECK_DDS_TYPE_SUPPORT(HeadAlignment);
ASTRODECK_DDS_TYPE_SUPPORT(AngularRate);
ASTRODECK_DDS_TYPE_SUPPORT(ServiceStatus);
ASTRODECK_DDS_TYPE_SUPPORT(CalibrationCommand);
ASTRODECK_DDS_TYPE_SUPPORT(EarthOrientationSeries);

#undef ASTRODECK_DDS_TYPE_SUPPORT

}  // namespace astrodeck::dds
