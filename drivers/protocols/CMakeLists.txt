# Owned by the drivers/protocols work; see the README's architecture section.
