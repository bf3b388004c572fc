# Owned by the drivers/sim work; see the README's architecture section.
