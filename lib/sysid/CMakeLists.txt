# Owned by the lib/sysid work; see the README's architecture section.
