# Owned by the drivers/real work; see the README's architecture section.
