// The generated message types (astrodeck::msg, from idl/) and the type support that
// Fast DDS needs for each, so that Writer<T> and Reader<T> need only the message type.
#pragma once

#include "commonPubSubTypes.h"
#include "sensorPubSubTypes.h"
#include "servicePubSubTypes.h"
#include "shipPubSubTypes.h"

namespace astrodeck::dds {

// TypeSupportFor<T>::type is the generated PubSubType of message type T.
template <typename T>
struct TypeSupportFor;

#define ASTRODECK_DDS_TYPE_SUPPORT(Type)    \
  template <>                               \
  struct TypeSupportFor<msg::Type> {        \
    using type = msg::Type##PubSubType;     \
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

#undef ASTRODECK_DDS_TYPE_SUPPORT

}  // namespace astrodeck::dds
