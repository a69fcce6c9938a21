# The default domain of a home humanoid. Format: docs/domain-format.md, schema: schemas/domain.schema.json.
name: home_robot
version: 1
description: Navigation, manipulation, gestures and control for a humanoid in a home.

# Words and phrases that carry no meaning for a command; removed before matching.
fillers: [um, umm, uh, uhh, er, erm, hmm, please, kindly, go ahead and, could you, can you, would you, will you,
          could you please, i want you to, i would like you to, i need you to, i'd like you to, id like you to,
          would you mind, you should, why don't you, why dont you]
# Removed only at the start or the end of a clause ("robot, stop"; "go to the kitchen now"), so that
# "say thank you" keeps its words.
edge_fillers: [hey, hey robot, okay, ok, so, well, robot, now, alright, thanks, thank you, just, right away, quickly, ah, oh]
# A clause that starts with one of these is never acted on (unless an expression says otherwise, e.g. "don't move").
negations: [don't, dont, don, do not, never, not, no don't, stop going, no need to, you don't have to, do not ever]
# A clause that begins with one of these is a stop, whatever follows ("stop walking immediately", "ok, halt").
stop_words: [stop, halt, freeze, emergency stop, abort]
# Self-corrections: what follows the last of these replaces what it corrects ("go to the kitchen, no wait, the
# bedroom"); ", no, ..." between two parts counts too.
corrections: [no wait, wait no, no no, i mean, i meant, actually, sorry, no sorry, or rather, make that, correction,
              scratch that and, change that to, oops]
# Multi-intent utterances are split here into an ordered plan.
separators: [and then, then, and after that, after that, afterwards, and, next, ", then", ","]
answers:
  "yes": ["yes", yeah, yep, yup, sure, correct, right, affirmative, do it, go ahead, please do, ok do it, yes please, that's right, okay]
  "no": ["no", nope, nah, negative, don't, do not, no thanks, wrong, not that]
  cancel: [cancel, never mind, nevermind, forget it, abort, stop, forget about it, cancel that]
units:
  m: {words: [m, meter, meters, metre, metres], dimension: length, scale: 1.0}
  cm: {words: [cm, centimeter, centimeters, centimetre, centimetres], dimension: length, scale: 0.01}
  ft: {words: [ft, foot, feet], dimension: length, scale: 0.3048}
  deg: {words: [deg, degree, degrees, "°"], dimension: angle, scale: 1.0}
# Used when the recognizer or the person gives no better list.
# The first three are offered in rejections; all of them bias the recognizer's prompt (with the world's names).
examples: ["go to the kitchen", "bring me the red cup", "turn left", "move forward two meters", "wave",
           "pick up the blue cup", "put the glass on the table", "find my keys", "follow me", "look at me",
           "turn around", "nod", "stop", "pause", "resume", "go home", "give it to me",
           # one phrase per unit word: tiny.en hears "fifty centimeters" as "50% to the gears" without them
           "move back thirty centimeters", "turn right sixty degrees"]
# act if confidence >= act; confirm if >= confirm; else reject (calibrated: docs/domain-format.md#decision).
decision: {act: 0.74, confirm: 0.5, asr_weight: 0.5}

# Words that mean the person speaking ("user" in slots and plans).
user_words: [me, us, myself, ourselves, where i am, my place, my position]
# Words that refer back (resolved from the dialog history and the world).
pronouns:
  it: [it, that, this, them, that one, this one, that thing, this thing]
  other: [other one, another one, the other one, other]
  one: [one]
  there: [there, over there, that place, back there]

risk_classes:
  low: {on_limit: confirm}
  motion: {on_limit: confirm}
  high: {on_limit: refuse, always_confirm: false}

# Synonyms of names the world publishes (places, furniture, object kinds); any world name is speakable as is.
synonyms:
  living room: [lounge, sitting room, family room, livingroom]
  bathroom: [restroom, washroom, toilet, loo]
  hallway: [hall, corridor, entrance]
  office: [study, workroom]
  bedroom: [bed room]
  charging station: [charger, charging dock, dock, docking station, base station]
  kitchen counter: [counter, countertop, kitchen bench]
  sofa: [couch, settee]
  shelf: [shelves, bookshelf, book shelf, shelving]
  cup: [mug]
  glass: [glass of water, drinking glass, a glass of water]
  water bottle: [bottle, bottle of water, water]
  keys: [key, car keys, house keys, keychain]
  ball: [toy ball]
  book: [novel]

# Before any WorldState arrives these are the world (the humanoid scene replaces them).
world_defaults:
  places:
    kitchen: {room: kitchen}
    living room: {room: living room}
    bedroom: {room: bedroom}
    bathroom: {room: bathroom}
    office: {room: office}
    hallway: {room: hallway}
    charging station: {room: hallway}
  furniture:
    kitchen counter: {room: kitchen}
    kitchen table: {room: kitchen}
    sofa: {room: living room}
    coffee table: {room: living room}
    shelf: {room: office}
    bed: {room: bedroom}
    desk: {room: office}
  objects:
    red cup: {kind: cup, color: red, room: kitchen, "on": kitchen counter}
    blue cup: {kind: cup, color: blue, room: kitchen, "on": kitchen counter}
    blue book: {kind: book, color: blue, room: living room, "on": coffee table}
    water bottle: {kind: water bottle, room: kitchen, "on": kitchen table}
    glass: {kind: glass, room: kitchen, "on": kitchen table}
    keys: {kind: keys, room: hallway}
    green ball: {kind: ball, color: green, room: living room}

# Whole tasks (people, described objects, questions and telling, compositions): the words the task reader
# (understanding/tasks.py) knows. docs/domain-format.md#tasks says what each list is for.
tasks:
  verbs:
    go: [go, head, walk, drive, navigate, proceed, travel, get to, come, enter, visit, reach, cruise, run, roll,
         bring me to, take me to,
         move to, move into, make your way, find your way, go over, head over, return, step, go back, head back]
    find: [find, locate, look for, search for, search, seek, seek for, spot, identify, detect, scan, see, check,
           discover, look around for, try to find, look, look in, search in, find out, pinpoint, point out,
           take a look, take a look at, have a look, have a look at, look around]
    meet: [meet, meet up with, greet, contact, approach, talk to, speak to, speak with, talk with, go see, see,
           say hello to, say hi to, introduce yourself to]
    take: [take, grab, pick up, pick, lift, remove, pick out, select, choose, carry, grasp, hold]
    fetch: [get, fetch, retrieve, obtain, acquire, collect, go get, go and get]
    bring: [bring, deliver, carry, bring back, give me, hand me, pass me, get me, fetch me, bring over, take back,
            i want, i need, i would like, i'd like, id like, may i have, can i have, could i have, i will have,
             let me have]
    put: [put, place, set, drop, leave, lay, deposit, move, relocate, transfer, store, put down, set down,
          place down, position, arrange, dump]
    give: [give, hand, pass, offer, present, serve, provide, hand over, give over, have it over, hand it over]
    follow: [follow, go after, come with, walk with, stay with, tail, chase, trail, track, keep up with,
             go along with, walk behind, go with, stick with, trail behind, follow behind, walk alongside, shadow]
    guide: [guide, lead, escort, direct, conduct, usher, show the way, show the way to, accompany, show, help]
    tell: [tell, say, speak, inform, let know, let me know, notify, report, mention, share, announce, disclose,
           reveal, describe, list, name, give me the name, explain, state, ask, relay, recite, tell me, detail,
           remind me, i need to know, i want to know, i would like to know, i'd like to know, provide]
    answer: [answer, respond, reply, respond to, answer to, reply to, take a question, take the question]
    count: [count, tally, find out how many]
    pour: [pour, pour out, fill]
  # what can be poured, and into what: "put some cereal in the bowl" is pouring, "put the cup on the table" is not
  pourable: [cereal, choco flakes, milk, water, water bottle, tea, coke, juice, coffee, spaghetti]
  containers: [bowl, bowls, glass, mug, cup]
  person_nouns: {person: "", people: "", someone: "", somebody: "", anyone: "", anybody: "", human: "", humans: "",
                 individual: "", persons: "", guest: "", visitor: "", guy: male, man: male, men: male, boy: male,
                 boys: male, gentleman: male, male: male, males: male, woman: female, women: female, girl: female,
                 girls: female, lady: female, ladies: female, female: female, females: female,
                 kid: "", child: "", operator: ""}
  plural_person_nouns: [people, persons, humans, men, boys, males, women, girls, ladies, females]
  person_pronouns: [her, him, them, they, their, his, hers, theirs, he, she, they're, he's, she's, hes, shes, theyre]
  object_pronouns: [it, that, this, these, those, them, it's]
  generic_objects: [object, objects, item, items, thing, things, stuff, article, articles, something, anything,
                    whatever, product, products]
  gestures:
    waving: [waving, waving their hand, waving their hands, waving their arm, waving his hand,
             waving her hand, waving at you, waving hands, waving hello]
    raising left arm: [raising their left arm, raising their left hand, raising his left arm, raising her left arm,
                       with their left arm up, with their left hand up, with the left arm up, with left arm raised,
                       left arm raised, raising the left arm, raised their left arm, holding up their left arm,
                       raising left hand, their left arm up, left hand up, left arm up, raised left arm, raised left hand,
                       their left arm raised, their left hand raised]
    raising right arm: [raising their right arm, raising their right hand, raising his right arm, raising her right arm,
                        with their right arm up, with their right hand up, with the right arm up, with right arm raised,
                        right arm raised, raising the right arm, raised their right arm, holding up their right arm,
                        raising right hand, their right arm up, right hand up, right arm up, raised right arm,
                        raised right hand, their right arm raised, their right hand raised]
    raising arm: [raising their arm, raising an arm, raising the arm, raising a hand, raising their hand, with a raised
                  arm, with their arm up, arm raised, hand raised, raise the arm, raising arm, raising hand, raised arm,
                  raised hand, their arm raised, their hand raised, their arm up, their hand up]
    pointing left: [pointing to the left, pointing left, pointing at the left, pointing leftward, points to the left,
                    pointing towards the left, points left, pointing to their left, pointing to his left, pointing to her left]
    pointing right: [pointing to the right, pointing right, pointing at the right, pointing rightward, points to the right,
                     pointing towards the right, points right, pointing to their right, pointing to his right,
                     pointing to her right]
    pointing: [pointing, i am pointing to, i am pointing at, i'm pointing to, i'm pointing at,
               pointing at, points]
  postures:
    sitting: [sitting, seated, sitting down, sits, sat, sitting person]
    standing: [standing, standing up, stands, upright]
    lying: [lying, lying down, laying, laying down, lies, on the floor, lying on the floor, sleeping, asleep]
  superlatives:
    heaviest: [heaviest, most heavy, weighs the most, weights the most, heaviest one, heavier, weighs more]
    lightest: [lightest, most light, weighs the least, lightest one, lighter, weighs less]
    biggest: [biggest, most big, bigger]  # "which cup is bigger": of those said, the most
    largest: [largest, big, large, most large, larger]
    smallest: [smallest, littlest, tiniest, smalled, most small, least big, small, smaller]
    thinnest: [thinnest, most thin, slimmest, skinniest, narrowest, thinner]
    tallest: [tallest, highest, taller]
    leftmost: [leftmost, left most, most left, furthest to the left, farthest to the left, far left, on the far left,
               furthest left, farthest left, at the left end, most to the left, the left most]
    rightmost: [rightmost, right most, most right, furthest to the right, farthest to the right, far right,
                on the far right, furthest right, farthest right, at the right end, most to the right]
  relations:
    on_top_of: [on top of, atop, resting on, sitting on top of, stacked on]
    above: [above, over]
    below: [below, under, underneath, beneath]
    behind: [behind, in back of, at the back of]
    in_front_of: [in front of, before]
    next_to: [next to, beside, besides, by the side of, near to, close to, adjacent to, alongside]
    left_of: [to the left of, left of, on the left of, at the left of, the left of, to the left side of, left from]
    right_of: [to the right of, right of, on the right of, at the right of, the right of, to the right side of, right from]
  categories:
    tableware: [dishes, dish, dishware, crockery, tableware]
    drink: [drinks, beverage, beverages, drink, something to drink, anything to drink]
    fruit: [fruits, fruit]
    food: [food, foods, snack, snacks, something to eat, anything to eat, things to eat, something to snack on]
    book: [books]
    electronics: [electronic, electronics, device, devices, gadget, gadgets]
    toy: [toys]
    personal item: [personal items, personal item, belongings]
  category_includes:  # a category that holds others: any fruit is food ("bring me something to eat": the apple)
    food: [fruit]
  topics:
    time: [the time, what time it is, what time is it, the current time, what the time is, wha time it is,
           time of day, what time]
    day: [what day it is, what day is it, the day, the day of the week, what day of the week it is, which day it is,
          what day of the week, today's day, what day today is, what day is today, what day its is, what today is,
          what day, what weekday it is, the weekday, a day of the week, what day of the week it is today,
          what day it is today]
    tomorrow: [what day tomorrow is, what day it is tomorrow, what day is tomorrow, tomorrow's day, the day tomorrow,
               what tomorrow is, what day is it tomorrow, what day will it be tomorrow, what day it will be tomorrow]
    date: [the date, today's date, what the date is, what date it is, what's the date, what is the date]
    joke: [a joke, joke, jokes, something funny, a funny story, a funny thing, a pun, something humorous]
    result: [the result, the total, what the total is, the answer, the count, the results]
    question: [question, a question, the question, their question, his question, her question, questions, an inquiry,
               the inquiry, a query, their inquiry, his inquiry, her inquiry, their query, a question for, the questions]
    color: [what color, which color, what colour, which colour, the color of, the colour of, what colors,
            what colours, what is the color of, what's the color of, what is the colour of]
    yourself: [something about yourself, about yourself, a thing about yourself, something personal, who you are,
               something about you, about you, a fact about yourself, a fact about you]
  person_questions:
    name: [the name of, the name, whose name, name of, their name, his name, her name, by name, who is there, name,
           is anyone, is there anyone, is anybody, is there anybody, is someone, is there someone, is somebody,
           is there somebody]
    pose: [the pose of, the pose, pose, what pose, posture, the posture of, position of the person, doing,
           what they are doing, what he is doing, what she is doing]
    gesture: [the gesture of, what gesture, which gesture, gesture]
    gender: [the gender of, gender, male or female, female or male, man or woman, woman or man, boy or girl,
             girl or boy, what gender, the sex of]
  holding:
    holding: [are you holding, do you have in your hand, are you carrying, is in your hand, do you hold, you have in
              your hands, are you holding right now]
  question_words: [how many, number of, what, which, where, who, what's, whats, whos, who's, how much, where's, wheres]
  question_prompt: "Hello{name}, what is your question?"
  about_me: "I am a home robot. I can find my way around the house, fetch and hand over things, follow and guide
    people, and tell you the time."
  jokes:
    - "Why did the robot go on vacation? It needed to recharge its batteries."
    - "I tried to make a belt out of watches. It was a waist of time."
    - "Why don't robots ever panic? They have nerves of steel."
  # a small set of questions the robot can answer (from the RoboCup@Home 2018 GPSR questions, MIT license)
  questions:
    - {q: "Who invented the C programming language?", a: "Ken Thompson and Dennis Ritchie."}
    - {q: "When was the C programming language invented?", a: "C was developed after B in 1972 at Bell Labs."}
    - {q: "Where does the term computer bug come from?", a: "From a moth trapped in a relay."}
    - {q: "Who invented the first compiler?", a: "Grace Brewster Murray Hopper invented it."}
    - {q: "Which robot is used in the Domestic Standard Platform League?", a: "The Toyota Human Support Robot."}
    - {q: "Do you have dreams?", a: "I dream of electric sheep."}
    - {q: "What is the capital of Canada?", a: "The capital of Canada is Ottawa."}
    - {q: "What is the origin of the name Canada?", a: "The name Canada comes from the Iroquois word Kanata, meaning village or settlement."}

slot_types:
  location: {world: [places, furniture, user], pronouns: [there]}
  surface: {world: [furniture, places], pronouns: [there]}
  object: {world: [object_kinds], pronouns: [it, other, one]}
  color:
    world: [object_colors]
    values: {red: [], blue: [], green: [], yellow: [], black: [], white: [], orange: [], purple: [], pink: [], brown: [], gray: [grey]}
  thing: {world: [object_names, furniture, places, user, people], pronouns: [it, other, there]}
  person: {world: [user, people]}
  someone: {world: [people]}  # a person other than the user (whom to guide)
  linear_direction:
    values: {forward: [forwards, ahead, straight, straight ahead, front, onward], backward: [backwards, back, backward, in reverse, reverse], left: [to left, leftwards, sideways left], right: [to right, rightwards, sideways right]}
  turn_direction:
    values: {left: [to left, leftwards, counterclockwise, anticlockwise, counter clockwise], right: [to right, rightwards, clockwise]}
  gesture:
    values: {wave: [waving, wave hello, wave hi, wave goodbye, say hi with your hand], nod: [nodding, nod your head, nod yes], bow: [bowing, take a bow, bow down], point: [pointing]}
  distance: {number: length, unit: m, min: 0.05, max: 3.0, hard_max: 20.0}
  angle: {number: angle, unit: deg, min: 1.0, max: 360.0, hard_max: 720.0}
  text: {free: true}

intents:
  stop:
    risk: low
    expressions: [stop, stop it, stop now, halt, freeze, emergency stop, stop moving, stop everything, don't move, do not move,
                  stop right there, stop robot, hold it, hold, abort, stop stop, whoa, cut it out]
    replies: {act: Stopping.}
  pause:
    risk: low
    expressions: [pause, wait, hold on, hang on, wait a moment, wait a second, wait a minute, pause for a moment, give me a moment, one moment, hold on a second]
    replies: {act: Pausing.}
  resume:
    risk: low
    expressions: [resume, continue, go on, carry on, keep going, go ahead, proceed, unpause, continue what you were doing, you can continue]
    replies: {act: Resuming.}
  return_home:
    risk: low
    expressions: ["[go, return, head, come, drive] [home, back home, back to base, to base, back to your base, back to charger]",
                  "[go, return] to your [base, dock, home, charging station, charger]", return home, go charge, go recharge,
                  "[go, return] [charge, recharge] (yourself)", "[dock, park] yourself", return to base]
    replies: {act: Going home.}
  status:
    risk: low
    expressions: [status, status report, report status, report, what is your status, what's your status, whats your status,
                  what are you doing, where are you, how is your battery, what is your battery level, battery status, give me status report, give me a status report]
    replies: {act: Here is my status.}
  navigate:
    risk: low
    slots: {location: {type: location, required: true}}
    expressions:
      - "[go, head, walk, drive, move, navigate, get, run, travel, proceed, roll] (over, on over, back, right) [to, into, toward, towards, in, inside, up to, down to, over to, through to] $location:location"
      - "[go, head, walk, drive, navigate, travel] (over) to $location:location (please, now, room)"
      - "[come, come over, come back] [to, here to] $location:location"
      - "[enter, visit, reach, approach] $location:location"
      - "[go, walk, head, drive, navigate, travel] (back) $location:location"
      - "take me to $location:location"
      - "goto $location:location"
      - "[let's go, lets go, let us go] to $location:location"
      - {text: "[come, come here, come to me, come over here, come over, come back, come back here, over here, here]", set: {"location": "user"}}
      - "[go, move] [over, up] to $location:location"
      - "[go, head, navigate, walk]"
      - "[go, head] to"
    replies:
      act: "Going to {the_location}."
      ask: {location: "Where should I go?"}
  move:
    risk: motion
    slots:
      direction: {type: linear_direction, required: true}
      distance_m: {type: distance, default: 1.0}
    expressions:
      - "[move, go, step, walk, drive, roll, head, back up, scoot, shift, slide] (you) $linear_direction:direction ($distance:distance_m)"
      - "[move, go, step, walk, drive, roll, head, scoot, shift, slide] $distance:distance_m (to, towards) $linear_direction:direction"
      - "[take, make] $distance:distance_m (step, steps) $linear_direction:direction"
      - "[take, make] (one, a) (step, steps) $linear_direction:direction"
      - "$linear_direction:direction $distance:distance_m"
      - "$distance:distance_m $linear_direction:direction"
      - {text: "[back up, reverse, back off] ($distance:distance_m)", set: {"direction": "backward"}}
      - "[move, step, go] (over) (a little, a bit, slightly) $linear_direction:direction (a little, a bit, slightly)"
      - "[move, step, go, drive, walk] (by) $distance:distance_m"
      - "[move, step, scoot, shift] (a bit, a little, slightly)"
      - "[move, step, go, scoot, shift, slide] (over) (a little, a bit, slightly) $linear_direction:direction (a little, a bit, slightly)"
    replies:
      act: "Moving {direction} {distance_m} meters."
      confirm: "Move {direction} {distance_m} meters? That is far. Say yes or no."
      refuse: "I can't move {distance_m} meters at once; at most {limit} meters."
      ask: {direction: "Which way should I move: forward, backward, left or right?", distance_m: "How far should I move?"}
  turn:
    risk: motion
    slots:
      direction: {type: turn_direction, required: true}
      angle_deg: {type: angle, default: 90.0}
    expressions:
      - "[turn, rotate, spin, face, pivot, swivel] (to, towards) (your, the) $turn_direction:direction (by) ($angle:angle_deg)"
      - "[turn, rotate, spin, pivot] (by) $angle:angle_deg (to, towards) (your, the) $turn_direction:direction"
      - "[turn, rotate, spin] (by) $angle:angle_deg"
      - {text: "[turn, spin, rotate] (yourself) around", set: {"angle_deg": 180.0, "direction": "left"}}
      - {text: "[do, make] (a) [u turn, about face, 180, one 80]", set: {"angle_deg": 180.0, "direction": "left"}}
      - "[turn, rotate, spin]"
      - "$turn_direction:direction turn"
      - "[make, take] (a) $turn_direction:direction (turn)"
    replies:
      act: "Turning {direction} {angle_deg} degrees."
      confirm: "Turn {angle_deg} degrees? Say yes or no."
      refuse: "I can't turn {angle_deg} degrees at once; at most {limit}."
      ask: {direction: "Which way should I turn, left or right?"}
  pick:
    risk: low
    slots:
      object: {type: object, required: true}
      color: {type: color}
      source: {type: surface}
    expressions:
      - "[pick up, pick, grab, take, get, lift, collect, hold, grasp, seize, pick out] ($color:color) $object:object (up)"
      - "[pick, lift, take] ($color:color) $object:object up"
      - "[pick up, pick, grab, take, get, lift] (this, that, these) ($color:color) $object:object [from, off, on, in, at, out of, inside, next to, near, by, off of] $surface:source"
      - "[pick up, grab, take, get, lift, hold, grasp]"
    replies:
      act: "Picking up {the_object}."
      ask: {object: "What should I pick up?", color: "{choices}?"}
  place:
    risk: low
    slots:
      target: {type: surface, required: true}
      object: {type: object}
      color: {type: color}
      source: {type: surface}
    expressions:
      - "[move, take, bring, carry, relocate, transfer, deliver] (this, that, these) ($color:color) $object:object (from $surface:source) [to, over to, into, onto, on, in] (that) $surface:target"
      - "[move, take, bring, carry, get] ($color:color) $object:object [in, on, at, that is in, that is on, that's in, which is in, which is on, that is by, by] $surface:source [to, over to, into, onto] $surface:target"
      - "[put, place] ($color:color) $object:object [that is in, that is on, that's in, which is in, which is on, that is by, from] $surface:source [on, onto, in, into] $surface:target"
      - "[put, place, set, drop, leave, lay, deposit, put down, set down, place down] (down) ($color:color) $object:object [on, onto, on top of, in, into, at, to, by, next to, down on] $surface:target"
      - "[put, place, set, drop, leave, lay, deposit] (down) ($color:color) $object:object down [on, onto, at, in] $surface:target"
      - "[put, place, set, drop, leave, lay, deposit] (it, that, this, them) (down) [on, onto, on top of, in, into, at, by, next to] $surface:target"
      - "[put, place, set, drop] (it, that, this) down"
      - "[put, place, set, drop, deposit] ($color:color) $object:object"
    replies:
      act: "Putting {the_object} on {the_target}."
      ask: {target: "Where should I put it?", object: "What should I put there?", color: "{choices}?"}
  give:
    risk: low
    slots:
      recipient: {type: person, default: user}
      recipient_location: {type: location}  # where the recipient is, when said
    expressions:
      - "[give, hand, pass, deliver, hand over] [it, that, this, them] (over) (to) $person:recipient"
      - "[give, hand, deliver] [it, them] (over) to $person:recipient (who is) [at, in, by, near] $location:recipient_location"
      - "[give, hand, pass] $person:recipient [it, that, this, them]"
      - "[hand, give, pass] [it, that, this, them] over"
      - "[give, hand, pass] (it, that, this) (over) (here)"
      - "[let go, release, release it, let it go, hand over]"
    replies:
      act: "Here you go."
  bring:
    risk: low
    expand: fetch
    slots:
      object: {type: object, required: true}
      color: {type: color}
      source: {type: location}
      recipient: {type: person, default: user}
      recipient_location: {type: location}  # where the recipient is, when said
    expressions:
      - "[bring, fetch, get, grab, take, carry, deliver, hand, pass, give, serve, retrieve] $person:recipient ($color:color) $object:object (from $location:source) (please)"
      - "[bring, fetch, get, grab, take, carry, deliver, give, hand, pass, serve, retrieve] (this, that, these) ($color:color) $object:object (from $location:source) [to, for] $person:recipient"
      - "[bring, fetch, carry, retrieve] ($color:color) $object:object (from $location:source) (here, over here, back, over)"
      - "[bring, fetch, get, grab, take, carry, give, hand, retrieve] ($color:color) $object:object [from, in, on, off, at, out of] $location:source [to, for, over to] $person:recipient"
      - "[bring, fetch, get, grab, take, carry, deliver, hand, pass, give, serve, retrieve] $person:recipient ($color:color) $object:object [from, in, on, off, at, out of, inside, by, near, off of] $location:source"
      - "[bring, get, give, hand] $person:recipient ($color:color) $object:object [that is, that are, that's, which is] [on, in, at, by] $location:source"
      # where the person is ("to Jamie at the counter", "to Taylor who is at the stove")
      - "[bring, take, deliver, give, hand] ($color:color) $object:object (from $location:source) [to, over to] $person:recipient (who is) [at, in, by] $location:recipient_location"
      - "[bring, give, hand, pass, deliver, present, take] (over) to $person:recipient ($color:color) $object:object (from $location:source)"
      - "[can, may, could] [i have, i get] ($color:color) $object:object (from $location:source)"
      - "[i want, i need, i would like, i'd like, id like, i'll have, give me] ($color:color) $object:object"
      - "[i want, i need, i would like, i'd like, id like] ($color:color) $object:object [from, in, on, at, off, out of, that is on, that is in] $location:source"
      - "[go, go and] [get, fetch, grab, bring, retrieve] $person:recipient ($color:color) $object:object (from $location:source)"
      - "[go, go and] [get, fetch, grab, bring, retrieve] $person:recipient ($color:color) $object:object [in, on, at, off, out of] $location:source"
      - "[bring, fetch] $person:recipient [something, it]"
      - "[bring, fetch] $person:recipient"
    replies:
      act: "Bringing {the_object} to {the_recipient}."
      ask: {object: "What should I bring?", color: "{choices}?"}
  find:
    risk: low
    slots:
      object: {type: object, required: true}
      color: {type: color}
      source: {type: location}
    expressions:
      - "[find, locate, search for, look for, search, seek, seek for, spot, where is, where are, where's, wheres, can you see, do you see, show me, go find, try to find] ($color:color) $object:object"
      - "[find, locate, search for, look for, search, seek, seek for, spot, where is, where are, where's, wheres, can you see, do you see, show me, go find, try to find, go look for, find me] ($color:color) $object:object [in, from, on, at, located in, near, inside, that is in, that's in, thats in, which is in, that is on, located at, located on] $location:source"
      - "[where is, where are, where's, wheres, tell me where, show me where] ($color:color) $object:object [is, are] [in, on, at, inside] $location:source"
      - "[is there, are there, is there any, are there any] ($color:color) $object:object [in, on, at, inside] $location:source"
      - "[look in, search, search in, look around, check] $location:source for ($color:color) $object:object"
      - "[find, locate, look for, search for]"
    replies:
      act: "Looking for {the_object}."
      ask: {object: "What should I look for?"}
  look_at:
    risk: low
    slots:
      target: {type: thing, required: true}
    expressions:
      - "[look at, look toward, look towards, face, watch, stare at, turn to, turn towards, turn toward, point your head at, observe, look over at, glance at, turn and look at] $thing:target"
      - {text: "look (over) [here, at me, this way, my way]", set: {"target": "user"}}
      - "[look at, watch, face]"
    replies:
      act: "Looking at {the_target}."
      ask: {target: "What should I look at?"}
  follow:
    risk: low
    slots:
      target: {type: person, default: user}
      source: {type: location}  # where to meet them ("follow Jamie from the shower")
      destination: {type: location}  # where they lead ("follow Jamie to the kitchen")
    expressions:
      - "[follow, come with, walk with, stay with, tail, keep up with, accompany, go with, stick with, go after, trail, trail behind, chase, follow behind, walk behind, go along with] $person:target"
      # not "go with"/"escort"/"take": leading someone somewhere is GPSR's guide, which the robot does not do
      - "[follow, trail] $person:target from $location:source (to $location:destination)"
      - "[follow, trail] $person:target to $location:destination"
      - {text: "[follow, come along, follow along, come with, walk behind] (behind) (me, us)", set: {"target": "user"}}
    replies:
      act: "Following {the_target}."
  gesture:
    risk: low
    slots:
      name: {type: gesture, required: true}
      target: {type: thing}
    expressions:
      - "$gesture:name (your hand, your arm, to me, at me, hello, hi, goodbye, for me, at us, please)"
      - "[do, make, give, perform, show, show me] (me, us) (a) $gesture:name (gesture)"
      - {text: "[greet me, greet, greet us, wave hello, wave goodbye, wave at me, wave to me] (with your hand)", set: {"name": "wave"}}
      - {text: "[bow, bow down] (to me, for me)", set: {"name": "bow"}}
      - {text: "point [at, to] $thing:target", set: {"name": "point"}}
      - "[do, make, perform] (a) gesture"
    replies:
      act: "Okay: {name}."
      ask: {name: "Which gesture: wave, nod, bow or point?"}
  say:
    risk: low
    slots:
      text: {type: text, required: true}
    expressions:
      - "[say, repeat, announce, tell everyone, repeat after me] $text:text"
      - "say [something, anything]"
    replies:
      act: ""  # the words are spoken by the plan's say step, when the robot gets to it
      confirm: "Should I say: {text}? Say yes or no."
      ask: {text: "What should I say?"}

  guide:
    risk: low
    expand: task
    slots:
      target: {type: someone, required: true}
      source: {type: location}  # where to meet them
      destination: {type: location, required: true}
    expressions:
      - "[guide, lead, escort, take, bring, accompany] $someone:target (from $location:source) [to, into, towards] $location:destination"
    replies:
      act: "Taking {target} to {the_destination}."
      ask: {destination: "Where should I take them?", target: "Whom should I guide?"}
  find_person:
    risk: low
    expand: task
    slots:
      target: {type: person, required: true}
      source: {type: location}
    expressions:
      - "[find, meet, locate, look for, greet] $person:target"
      - "[find, meet, locate, look for, greet] $person:target [in, at, near, by] $location:source"
    replies:
      act: "Looking for {target}."
  tell:
    risk: low
    expand: task
    slots:
      # about: time | day | tomorrow | date | joke | yourself | count | which | where | holding | name | pose |
      #        gender | gesture | carrying (what a person holds) | message (passed on to someone)
      about: {type: text, required: true}
      recipient: {type: person, default: user}
    expressions:
      - {text: "[tell, say, give] $person:recipient the time", set: {"about": "time"}}
      - {text: "what time is it", set: {"about": "time"}}
    replies:
      act: "{about}"
  answer:
    risk: low
    expand: task
    slots:
      recipient: {type: person, default: user}
      question: {type: text}  # one of the listed questions (tasks.questions)
    expressions:
      - "[answer, respond to] $person:recipient"
    replies:
      act: ""
  pour:
    risk: low
    expand: task
    slots:
      object: {type: object, required: true}
      target: {type: thing, required: true}  # the container
    expressions:
      - "pour (some) (the) $object:object [into, in] $thing:target"
    replies:
      act: "Pouring {the_object} into {the_target}."
  cancel:
    risk: low
    expressions: [cancel, cancel that, cancel it, never mind, nevermind, forget it, forget about it, forget that,
                  scratch that, cancel the task, cancel the last command, abort that, drop it]
    replies: {act: "Okay, cancelled."}

failures:
  - {match: [out of reach, too far, cannot reach, can't reach, unreachable], reply: "I couldn't {action}: {reason}.", alternative: "I can move closer and try again."}
  - {match: [blocked, obstacle, no path, path], reply: "I couldn't {action}: {reason}.", alternative: "I can try another way if you clear the path."}
  - {match: [not found, cannot see, can't see, not visible, no such], reply: "I couldn't {action}: {reason}.", alternative: "I can look in another room."}
  - {match: [grasp, slipped, dropped], reply: "I couldn't {action}: {reason}.", alternative: "I can try to grasp it again."}
  - {match: [], reply: "I couldn't {action}: {reason}.", alternative: ""}
