# Lockstep pacing (sim_bridge ~pacing lockstep). Each racing node publishes one on
# /drone_racing/lockstep/<node> when it has handled the control tick at header.stamp, so the
# nodes downstream know which of its messages belong to that tick and in what order it sent them.
# In realtime pacing the same messages are heartbeats (the bridge reports a node that falls behind).
Header header        # the control tick's sim time
string node          # the publishing node's name
bool ready           # the start handshake: the node's inputs and outputs are connected (no tick yet)
string[] topics      # the node's lockstep outputs (resolved names)
uint8[] sequence     # the messages published since its previous tick, in publish order, as indices into topics
