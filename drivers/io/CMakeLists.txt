# Owned by the drivers/io work; see the README's architecture section.
