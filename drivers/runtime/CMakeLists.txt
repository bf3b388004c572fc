# Owned by the drivers/runtime work; see the README's architecture section.
