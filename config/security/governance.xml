<?xml version="1.0" encoding="utf-8"?>
<!-- DDS Security governance of every skein domain (0..230), signed by `skein-pki` into
     governance.p7s. Why these choices (config/README.md, "Security"):
     - join access control on, no unauthenticated participants: a process without a certificate
       of the skein CA cannot discover, read or write anything;
     - discovery and liveliness ENCRYPT: endpoint discovery (topics, partitions = identities) and
       liveliness assertions are confidential and authenticated;
     - per topic: read and write access control (the permissions files), discovery protection,
       data ENCRYPT (AES-GCM: payload confidential and tamper-proof) and metadata SIGN (GMAC over
       every submessage, so no outsider can forge a HEARTBEAT, GAP or ACKNACK that makes a
       reliable reader skip or re-request samples; the payload is already encrypted, so ENCRYPT
       here would encrypt it twice);
     - rtps_protection NONE: submessage and payload protection already cover every submessage of
       the user topics and of secure discovery; whole-message protection would add a third MAC
       only for INFO_TS/INFO_DST headers, which skein does not rely on (the sample carries its
       own source time). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="omg_shared_ca_domain_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>0</min><max>230</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
