#include "ffrig/rig/channels.hpp"

#include <cctype>

namespace ffrig::rig {

const ChannelInfo* find_channel(const std::string& name) {
  for (const ChannelInfo& c : kChannels)
    if (name == c.name) return &c;
  return nullptr;
}

bool per_sample_channel(const std::string& name) {
  const ChannelInfo* c = find_channel(name);
  return c && c->rate == ChannelRate::kPerSample;
}

std::string channels_regex() {
  std::string re = "(";
  for (const ChannelInfo& c : kChannels) {
    if (re.size() > 1) re += "|";
    re += c.name;  // names hold only capitals and underscores: nothing to escape
  }
  return re + ")";
}

std::string heartbeat_channel(const std::string& process) {
  std::string up;
  for (char c : process) up += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return channel::kHeartbeatPrefix + up;
}

std::string channel_bus_text(const ChannelInfo& c) {
  return c.port_offset == 0 ? "url" : "url port + " + std::to_string(c.port_offset);
}

int channel_port_offset(const std::string& name) {
  const ChannelInfo* c = find_channel(name);
  return c ? c->port_offset : 0;
}

std::string channels_markdown() {
  std::string s =
      "| channel | type | publisher | subscribers | rate | bus | what |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const ChannelInfo& c : kChannels)
    s += std::string("| ") + c.name + " | `" + c.type + "` | " + c.publisher + " | " +
         c.subscribers + " | " + c.rate_text + " | " + channel_bus_text(c) + " | " + c.meaning +
         " |\n";
  return s;
}

nlohmann::json channels_json() {
  nlohmann::json rows = nlohmann::json::array();
  for (const ChannelInfo& c : kChannels)
    rows.push_back({{"channel", c.name},
                    {"type", c.type},
                    {"publisher", c.publisher},
                    {"subscribers", c.subscribers},
                    {"rate", c.rate_text},
                    {"bus", channel_bus_text(c)},
                    {"port_offset", c.port_offset},
                    {"meaning", c.meaning}});
  return rows;
}

}  // namespace ffrig::rig
