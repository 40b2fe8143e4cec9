# Race progress from the simulator's referee.
Header header
uint8 RUNNING=0
uint8 COMPLETED=1
uint8 COLLISION=2
uint8 TIMEOUT=3
uint8 INTERRUPTED=4
uint8 WAITING=5                     # not armed yet
uint8 outcome
bool armed
bool finished                       # true once, on the finish event, and in every message after
uint32 gates_passed
uint32 gates_total
string next_gate
float64 race_time                   # s since arming
float64 lap_time                    # time of the last gate, when completed
float64 score
