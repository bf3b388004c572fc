# Owned by the lib/models work; see the README's architecture section.
