Header header
IRMarker[] markers
