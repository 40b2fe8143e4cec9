Header header
GateEstimate[] gates                # in race order
