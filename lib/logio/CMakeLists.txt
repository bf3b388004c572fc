# Owned by the lib/logio work; see the README's architecture section.
