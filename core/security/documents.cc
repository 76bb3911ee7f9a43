#include "core/security/documents.h"

#include <ctime>
#include <sstream>

namespace pse::security {
namespace {

constexpr char kDomains[] = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";

std::string XmlTime(TimePoint t) {
  const time_t seconds = std::chrono::system_clock::to_time_t(t);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  return text;
}

void TopicList(std::ostringstream& xml, const char* element, const std::vector<std::string>& topics,
               const std::string& partition) {
  if (topics.empty()) return;
  xml << "        <" << element << ">\n          <topics>";
  for (const std::string& topic : topics) xml << "<topic>" << topic << "</topic>";
  xml << "</topics>\n          <partitions><partition>" << partition << "</partition></partitions>\n        </"
      << element << ">\n";
}

}  // namespace

std::string GovernanceXml() {
  std::ostringstream xml;
  xml << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      )" << kDomains << R"(
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>pse_*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
  return xml.str();
}

std::string PermissionsXml(const RoleGrant& grant, const std::string& subject, const Validity& validity,
                           const std::string& partition) {
  std::ostringstream xml;
  xml << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="pse_)" << grant.role << R"(">
      <subject_name>)" << subject << R"(</subject_name>
      <validity><not_before>)" << XmlTime(validity.not_before) << "</not_before><not_after>"
      << XmlTime(validity.not_after) << R"(</not_after></validity>
      <allow_rule>
        )" << kDomains << "\n";
  TopicList(xml, "publish", grant.publish, partition);
  TopicList(xml, "subscribe", grant.subscribe, partition);
  xml << R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return xml.str();
}

}  // namespace pse::security
