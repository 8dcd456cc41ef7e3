# protocol/messages: the stream protocol's messages (docs/protocol.md). Pure code, no threads.
target_sources(emalive_protocol PRIVATE
  messages/binary_header.cpp
  messages/client_message.cpp
  messages/coils_encoder.cpp
  messages/mesh_encoder.cpp
  messages/server_messages.cpp
)
